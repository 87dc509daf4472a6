# navfuse::factors — one Ceres cost function per header (autodiff functors).
add_library(navfuse_factors INTERFACE)
add_library(navfuse::factors ALIAS navfuse_factors)
target_compile_features(navfuse_factors INTERFACE cxx_std_17)
target_include_directories(navfuse_factors INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(navfuse_factors INTERFACE Ceres::ceres Eigen3::Eigen)
