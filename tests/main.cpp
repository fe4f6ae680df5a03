// The one Catch2 v2 main of every test binary (compiled once).
#define CATCH_CONFIG_MAIN
#include <catch2/catch.hpp>
