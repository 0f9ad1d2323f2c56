find_package(SQLiteCpp REQUIRED)
knotmark_test(registry_tests SOURCES registry_test.cpp LIBS knotmark::knotmark SQLiteCpp)
