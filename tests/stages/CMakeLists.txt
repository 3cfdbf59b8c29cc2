# End-to-end tests of each stage executable: tests/stages/<stage>_test.cc → test_stage_<stage>.
foreach(stage simulate segment annotate fuse)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${stage}_test.cc)
    semexp_test(test_stage_${stage} SOURCES ${stage}_test.cc LIBS semexp_db semexp_io)
    target_include_directories(test_stage_${stage} PRIVATE ${PROJECT_SOURCE_DIR})
    add_dependencies(test_stage_${stage} semexp-${stage})
  endif()
endforeach()
