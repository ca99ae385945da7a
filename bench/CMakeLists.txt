add_executable(gcd-bench gcd_bench.cpp)
target_link_libraries(gcd-bench PRIVATE gcd_core)
