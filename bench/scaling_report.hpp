// The scaling table the benchmark program prints after its runs (cases of bench_scaling.cpp), and
// its plot as an SVG file (bench/scaling.svg is one, made with --itasc_scaling_svg).
#pragma once

#include <map>
#include <string>

namespace itasc::bench {

// medians, cpu_medians: median real and CPU time (ns) by benchmark name; not_ok: each case's
// largest not_ok counter. Prints nothing when no scaling case ran. svg_path: "" for no plot; the
// plot shows CPU time (on a shared machine the better estimate of a quiet machine's real time).
void print_scaling(const std::map<std::string, double>& medians,
                   const std::map<std::string, double>& cpu_medians,
                   const std::map<std::string, double>& not_ok, const std::string& svg_path,
                   const std::string& svg_note);

}  // namespace itasc::bench
