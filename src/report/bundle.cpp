// The viewer bundle is assembled into the library (.incbin), so a report needs no file beside
// the itasc binary and works the same installed or in the build tree.
#include "bundle.hpp"

// ITASC_REPORT_BUNDLE: the absolute path of the bundle, given by CMake.
asm(".section .rodata\n"
    ".balign 16\n"
    ".global itasc_report_bundle_begin\n"
    ".hidden itasc_report_bundle_begin\n"
    "itasc_report_bundle_begin:\n"
    ".incbin \"" ITASC_REPORT_BUNDLE "\"\n"
    ".global itasc_report_bundle_end\n"
    ".hidden itasc_report_bundle_end\n"
    "itasc_report_bundle_end:\n"
    ".byte 0\n"
    ".previous\n");

extern "C" const char itasc_report_bundle_begin[];
extern "C" const char itasc_report_bundle_end[];

namespace itasc::report {
std::string_view viewer_bundle() {
  return {itasc_report_bundle_begin,
          static_cast<std::size_t>(itasc_report_bundle_end - itasc_report_bundle_begin)};
}
}  // namespace itasc::report
