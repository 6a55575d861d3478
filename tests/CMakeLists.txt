# One test executable per library; each links only its own library (design.md dependency rule).
foreach(lib ${LBMIX_LIBRARIES})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${lib}/CMakeLists.txt)
    add_subdirectory(${lib})
  endif()
endforeach()
