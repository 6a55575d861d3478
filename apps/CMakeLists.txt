add_executable(lbmix main.cpp report.cpp bench.cpp calibrate.cpp run.cpp settle.cpp tank.cpp)
# apps/ depends on libcoupling alone (design.md): the other libraries come through it.
target_link_libraries(lbmix PRIVATE lbmix::coupling CLI11::CLI11 fmt::fmt lbmix_options)
install(TARGETS lbmix RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
