# One thin executable per stage: semexp-<stage>.
function(semexp_stage name)
  add_executable(semexp-${name} ${name}/main.cc)
  target_link_libraries(semexp-${name} PRIVATE semexp_app ${ARGN})
  semexp_warnings(semexp-${name})
endfunction()

semexp_stage(simulate semexp_sensor)
