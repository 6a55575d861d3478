add_executable(lbmix main.cpp report.cpp bench.cpp calibrate.cpp run.cpp settle.cpp)
target_link_libraries(lbmix PRIVATE lbmix::coupling lbmix::lbm lbmix::ibm lbmix::particles CLI11::CLI11 fmt::fmt lbmix_options)
install(TARGETS lbmix RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
