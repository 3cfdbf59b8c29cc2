semexp_test(test_db
  SOURCES database_test.cc stage_run_test.cc stores_test.cc
  LIBS semexp_db SQLite::SQLite3)
