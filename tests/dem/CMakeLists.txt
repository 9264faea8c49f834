# Tests of dem/.
softsand_add_test_exe(test_dem
  test_contact.cpp
  test_system.cpp
  test_walls.cpp
  test_input.cpp
)
target_link_libraries(test_dem PRIVATE softsand_dem)
