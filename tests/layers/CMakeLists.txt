# The layers go one way: algorithm modules include and link no formats, run database, stage
# runner, CLI11 or SQLite (docs/architecture.md). The self-test adds a bad include and a bad link
# to a copy of the tree and requires that both are reported, so the check can fail.
add_test(NAME layers COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_layers.py
         ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/layers)
add_test(NAME layers_self_test
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_layers.py --self-test
         ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/layers)
