# One static library per module; stages link the ones they need. A module folder without a
# CMakeLists.txt yet is skipped, so modules can land one at a time.
foreach(module core db io world render app sensor segmentation cloud map planner metrics plot
    report import audit)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
