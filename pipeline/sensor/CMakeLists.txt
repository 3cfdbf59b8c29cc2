# The simulated RGB-D sensor: a rendered view → what a flight records of it.
add_library(semexp_sensor STATIC sensor_frame.cc)
target_link_libraries(semexp_sensor PUBLIC semexp_core semexp_render)
semexp_warnings(semexp_sensor)
