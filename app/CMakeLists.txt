add_executable(couette main.cpp couette_commands.cpp)
target_link_libraries(couette PRIVATE couette_sim CLI11::CLI11)
