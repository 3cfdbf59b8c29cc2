# The simulated RGB-D sensor: world + renderer → flights (semexp-simulate, later the explore loop).
add_library(semexp_sensor STATIC simulate.cc)
target_link_libraries(semexp_sensor PUBLIC semexp_app semexp_world semexp_render semexp_io)
semexp_warnings(semexp_sensor)
