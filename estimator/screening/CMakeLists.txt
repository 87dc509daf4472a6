# navfuse::screening — the drive checks: what is cleaned, what is flagged.
add_library(navfuse_screening
  screening.cc
  handedness.cc
)
add_library(navfuse::screening ALIAS navfuse_screening)
target_compile_features(navfuse_screening PUBLIC cxx_std_17)
target_link_libraries(navfuse_screening
  PUBLIC navfuse::classical
  PRIVATE navfuse::build_flags)
