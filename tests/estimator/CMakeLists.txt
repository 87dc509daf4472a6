# One test program per estimator folder (tests mirror estimator/).
add_subdirectory(common)
add_subdirectory(classical)
add_subdirectory(screening)
add_subdirectory(simulation)
add_subdirectory(smoother)
add_subdirectory(outputs)
add_subdirectory(jobs)
