# One static library per module; stages link the ones they need.
add_subdirectory(core)
add_subdirectory(db)
add_subdirectory(io)
add_subdirectory(world)
add_subdirectory(render)
add_subdirectory(sensor)
add_subdirectory(app)
