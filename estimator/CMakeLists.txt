# navfuse's estimators, one library per role, in dependency order (an include never runs back
# up): common <- classical <- screening; common + factors <- smoother; common <- simulation;
# classical + smoother <- outputs <- jobs.
add_subdirectory(common)
add_subdirectory(classical)
add_subdirectory(screening)
add_subdirectory(smoother)
add_subdirectory(simulation)
add_subdirectory(outputs)
add_subdirectory(jobs)
