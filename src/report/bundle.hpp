// The viewer (web/report, bundled by esbuild at build time) as bytes of this library.
#pragma once

#include <string_view>

namespace itasc::report {
std::string_view viewer_bundle();
}
