# tools/plot: teleop-plot (bash + gnuplot) turns a recording into PNG figures.
install(PROGRAMS teleop-plot DESTINATION ${CMAKE_INSTALL_BINDIR})
