#include "dem/dem_system.hpp"

#include <doctest/doctest.h>

using namespace softsand;
using namespace softsand::dem;

TEST_CASE("placeholder") { CHECK(true); }
