# One static library per module; stages link the ones they need. The layers (docs/architecture.md)
# go one way, and tests/layers checks it: algorithms (core … plot) link no formats, run database,
# stage runner, CLI11 or SQLite; formats (io) and the run database (db) sit above them, the stage
# runner (app) above those, and the stage bodies (stages) on top.
foreach(module core world render sensor segmentation cloud map planner metrics plot
    io db app import report audit stages)
  add_subdirectory(${module})
endforeach()

# What each library links, for tests/layers (one file per target, its direct link libraries).
foreach(module core world render sensor segmentation cloud map planner metrics plot
    io db app import report audit stages)
  get_property(targets DIRECTORY ${module} PROPERTY BUILDSYSTEM_TARGETS)
  foreach(target ${targets})
    get_target_property(type ${target} TYPE)
    if(type STREQUAL "INTERFACE_LIBRARY")
      get_target_property(links ${target} INTERFACE_LINK_LIBRARIES)
    elseif(type STREQUAL "STATIC_LIBRARY")
      get_target_property(links ${target} LINK_LIBRARIES)
    else()
      continue()
    endif()
    if(NOT links)
      set(links "")
    endif()
    file(WRITE ${CMAKE_BINARY_DIR}/layers/${target}.txt "${links}")
  endforeach()
endforeach()
