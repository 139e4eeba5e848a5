// Helpers the generators share (not public).
#pragma once

#include <string>
#include <string_view>

#include "itasc/codegen/deployment.hpp"
#include "itasc/codegen/generate.hpp"

namespace itasc::codegen::detail {

// The last component of a path: "examples/open_drawer/app.lua" -> "app.lua".
std::string base_name(std::string_view path);
// A number as a reader writes it, exactly: the shortest text that reads back to the same double
// ("1", "0.35", "1e-06").
std::string number(double v);
// For names used as identifiers (Orocos components, C++ variables): [A-Za-z0-9_] kept, the rest
// '_'.
std::string identifier(std::string_view s);
// XML text escaping (&, <, >, ").
std::string xml_escape(std::string_view s);

// A driver type that lives in its own library of the installed package.
struct DriverLibrary {
  std::string_view type;     // "itasc::RosDriver"
  std::string component;     // find_package(itasc COMPONENTS <component>), itasc::<component>
  std::string header;        // "" : none needed
  std::string registration;  // a statement at namespace scope ("" : it registers itself)
};
const DriverLibrary* driver_library(std::string_view type);  // nullptr: in itasc::itasc

// The targets, each in its own file.
Output generate_dot(const model::Model& m, const Deployment& d, const Options& o,
                    Diagnostics& diags);
Output generate_orocos(const model::Model& m, const Deployment& d, const Options& o,
                       Diagnostics& diags);
Output generate_cpp(const model::Model& m, const Deployment& d, const Options& o,
                    Diagnostics& diags);
Output generate_ros(const model::Model& m, const Deployment& d, const Options& o,
                    Diagnostics& diags);

}  // namespace itasc::codegen::detail
