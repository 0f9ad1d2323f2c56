find_package(SQLiteCpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
knotmark_test(registry_tests SOURCES registry_test.cpp LIBS knotmark::knotmark SQLiteCpp nlohmann_json::nlohmann_json)
