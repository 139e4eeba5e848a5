// The scaling table the benchmark program prints after its runs (cases of bench_scaling.cpp), and
// its plot as an SVG file (bench/scaling.svg is one, made with --itasc_scaling_svg).
#pragma once

#include <map>
#include <string>

namespace itasc::bench {

// medians: median real time (ns) by benchmark name; not_ok: each case's not_ok counter summed
// over its repetitions. Prints nothing when no scaling case ran. svg_path: "" for no plot.
void print_scaling(const std::map<std::string, double>& medians,
                   const std::map<std::string, double>& not_ok, const std::string& svg_path,
                   const std::string& svg_note);

}  // namespace itasc::bench
