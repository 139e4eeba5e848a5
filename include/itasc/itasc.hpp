// Everything a program embedding itasc needs, in one include:
//
//   #include <itasc/itasc.hpp>
//   itasc::Diagnostics diags;
//   auto app = itasc::load("app.lua", {}, diags);          // every check `itasc check` makes
//   auto engine = itasc::runtime::Engine::deploy(*app, {}, diags);
//
// With CMake: find_package(itasc) and target_link_libraries(my_program PRIVATE itasc::itasc).
// With pkg-config: `pkg-config --cflags --libs itasc`.
#pragma once

#include "itasc/core/diagnostic.hpp"
#include "itasc/core/source.hpp"
#include "itasc/load.hpp"
#include "itasc/model/model.hpp"
#include "itasc/runtime/engine.hpp"
#include "itasc/runtime/io.hpp"
#include "itasc/runtime/registry.hpp"
