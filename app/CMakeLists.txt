add_executable(couette main.cpp)
target_link_libraries(couette PRIVATE couette_sim CLI11::CLI11)
