#include "model/aben.hpp"
#include <gtest/gtest.h>
