#include "scaling_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <regex>
#include <sstream>
#include <vector>

namespace itasc::bench {

namespace {

struct Series {
  std::string solver, what;  // "HQP", "cycle"
  int levels = 0;
  std::map<int, double> ns;  // by joint count
  double not_ok = 0.0;
};

// Least-squares slope of log(t) over log(n): t ~ n^slope.
double growth_exponent(const std::map<int, double>& ns) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  const double k = static_cast<double>(ns.size());
  for (const auto& [n, t] : ns) {
    const double x = std::log(n), y = std::log(t);
    sx += x, sy += y, sxx += x * x, sxy += x * y;
  }
  return (k * sxy - sx * sy) / (k * sxx - sx * sx);
}

// Slope between the two largest joint counts.
double last_slope(const std::map<int, double>& ns) {
  auto b = ns.rbegin();
  auto a = std::next(b);
  return std::log(b->second / a->second) / std::log(static_cast<double>(b->first) / a->first);
}

void write_svg(const std::vector<Series>& series, const std::string& path,
               const std::string& note) {
  // Log-log axes: joints 5..150, time 0.3 us .. 3 ms.
  const double W = 760, H = 480, L = 70, R = 200, T = 40, B = 60;
  const double x0 = std::log10(5.0), x1 = std::log10(150.0), y0 = std::log10(0.3),
               y1 = std::log10(3000.0);
  auto X = [&](double n) { return L + (std::log10(n) - x0) / (x1 - x0) * (W - L - R); };
  auto Y = [&](double us) { return H - B - (std::log10(us) - y0) / (y1 - y0) * (H - T - B); };
  std::ostringstream s;
  s << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << W << "\" height=\"" << H
    << "\" font-family=\"sans-serif\" font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" "
       "fill=\"white\"/>\n";
  s << "<text x=\"" << L
    << "\" y=\"22\" font-size=\"14\">Median CPU time per solve (dashed) and per engine cycle "
       "(solid) against the joint count</text>\n";
  for (int n : {7, 14, 28, 56, 112}) {
    s << "<line x1=\"" << X(n) << "\" y1=\"" << T << "\" x2=\"" << X(n) << "\" y2=\"" << H - B
      << "\" stroke=\"#ddd\"/>\n<text x=\"" << X(n) << "\" y=\"" << H - B + 16
      << "\" text-anchor=\"middle\">" << n << "</text>\n";
  }
  for (double us : {1.0, 10.0, 100.0, 1000.0}) {
    s << "<line x1=\"" << L << "\" y1=\"" << Y(us) << "\" x2=\"" << W - R << "\" y2=\"" << Y(us)
      << "\" stroke=\"#ddd\"/>\n<text x=\"" << L - 6 << "\" y=\"" << Y(us) + 4
      << "\" text-anchor=\"end\">"
      << (us >= 1000 ? "1 ms" : (us >= 100 ? "100 us" : (us >= 10 ? "10 us" : "1 us")))
      << "</text>\n";
  }
  s << "<line x1=\"" << L << "\" y1=\"" << Y(1000) << "\" x2=\"" << W - R << "\" y2=\"" << Y(1000)
    << "\" stroke=\"#c00\" stroke-dasharray=\"2,3\"/>\n";
  s << "<text x=\"" << (L + W - R) / 2 << "\" y=\"" << H - 22
    << "\" text-anchor=\"middle\">joints (log scale)</text>\n";
  s << "<text x=\"16\" y=\"" << (T + H - B) / 2 << "\" transform=\"rotate(-90 16 "
    << (T + H - B) / 2 << ")\" text-anchor=\"middle\">median time (log scale)</text>\n";
  s << "<text x=\"" << L << "\" y=\"" << H - 6 << "\" font-size=\"10\" fill=\"#555\">" << note
    << "</text>\n";
  const char* colours[] = {"#1f77b4", "#2ca02c", "#17becf", "#d62728", "#ff7f0e", "#9467bd"};
  int legend = 0;
  for (const Series& ser : series) {
    const int c = (ser.solver == "HQP" ? 3 : 0) + (ser.levels / 2 - 1);
    std::ostringstream pts;
    for (const auto& [n, ns] : ser.ns) pts << X(n) << "," << Y(ns / 1e3) << " ";
    s << "<polyline fill=\"none\" stroke=\"" << colours[c % 6] << "\" stroke-width=\"1.6\""
      << (ser.what == "solve" ? " stroke-dasharray=\"5,3\"" : "") << " points=\"" << pts.str()
      << "\"/>\n";
    if (ser.what == "cycle") {
      const double ly = T + 16 + 18 * legend++;
      s << "<line x1=\"" << W - R + 12 << "\" y1=\"" << ly - 4 << "\" x2=\"" << W - R + 34
        << "\" y2=\"" << ly - 4 << "\" stroke=\"" << colours[c % 6]
        << "\" stroke-width=\"2\"/>\n<text x=\"" << W - R + 40 << "\" y=\"" << ly << "\">"
        << ser.solver << ", " << ser.levels << " levels</text>\n";
    }
  }
  s << "</svg>\n";
  std::ofstream f(path);
  f << s.str();
  std::printf("scaling plot written to %s\n", path.c_str());
}

// One table (real or CPU time) of the scaling cases; returns its series.
std::vector<Series> table(const std::map<std::string, double>& medians,
                          const std::map<std::string, double>& not_ok, const char* title) {
  static const std::regex re("Scaling/(WDLS|HQP)/L([0-9]+)/n([0-9]+)/(solve|cycle)");
  std::map<std::string, Series> by_key;
  for (const auto& [name, ns] : medians) {
    std::smatch m;
    if (!std::regex_match(name, m, re)) continue;
    const std::string key = m[4].str() + "/" + m[1].str() + "/" + m[2].str();
    Series& s = by_key[key];
    s.what = m[4];
    s.solver = m[1];
    s.levels = std::stoi(m[2]);
    s.ns[std::stoi(m[3])] = ns;
    if (const auto it = not_ok.find(name); it != not_ok.end()) s.not_ok += it->second;
  }
  std::vector<Series> series;
  if (by_key.empty()) return series;
  for (auto& [k, s] : by_key) series.push_back(s);
  std::sort(series.begin(), series.end(), [](const Series& a, const Series& b) {
    return std::tie(b.what, a.solver, a.levels) <
           std::tie(a.what, b.solver, b.levels);  // solve first
  });
  std::printf(
      "\nScaling: median %s, us (exponent: least-squares fit of t ~ n^e over the joint counts; "
      "56->112: the slope between the two largest)\n",
      title);
  std::printf("%-20s %9s %9s %9s %9s %9s %8s %9s %7s\n", "case", "n=7", "n=14", "n=28", "n=56",
              "n=112", "exponent", "56->112", "not Ok");
  for (const Series& s : series) {
    char label[64];
    std::snprintf(label, sizeof label, "%s %s L%d", s.solver.c_str(), s.what.c_str(), s.levels);
    std::printf("%-20s", label);
    for (int n : {7, 14, 28, 56, 112}) {
      const auto it = s.ns.find(n);
      if (it == s.ns.end())
        std::printf(" %9s", "-");
      else
        std::printf(" %9.2f", it->second / 1e3);
    }
    if (s.ns.size() >= 2)
      std::printf(" %8.2f %9.2f", growth_exponent(s.ns), last_slope(s.ns));
    else
      std::printf(" %8s %9s", "-", "-");
    std::printf(" %7.0f\n", s.not_ok);
  }
  return series;
}

}  // namespace

void print_scaling(const std::map<std::string, double>& medians,
                   const std::map<std::string, double>& cpu_medians,
                   const std::map<std::string, double>& not_ok, const std::string& svg_path,
                   const std::string& svg_note) {
  const std::vector<Series> series = table(medians, not_ok, "real time");
  if (series.empty()) return;
  const std::vector<Series> cpu = table(cpu_medians, not_ok, "CPU time");
  double total_not_ok = 0.0;
  for (const Series& s : series) total_not_ok += s.not_ok;
  std::printf(
      "algorithm: per level O(m n r) for m = 6 rows in a null space of dimension r <= n (WDLS: "
      "A Z and the reflectors applied to Z; HQP: the same and its r x r factor): exponent 2 in n "
      "at a fixed number of levels; HQP's active set adds O(r^2) per bound it activates "
      "(exponent 3 only when O(n) bounds are active)\n");
  const auto target = medians.find("Scaling/HQP/L6/n112/cycle");
  if (target != medians.end()) {
    const auto c = cpu_medians.find(target->first);
    std::printf(
        "target: 112-joint 6-level HQP cycle < 1000 us (real time): %.1f us, %s (CPU time %.1f "
        "us); every solve and cycle Ok: %s\n",
        target->second / 1e3, target->second < 1e6 ? "met" : "NOT MET",
        c == cpu_medians.end() ? 0.0 : c->second / 1e3, total_not_ok == 0.0 ? "yes" : "NO");
  }
  if (!svg_path.empty()) write_svg(cpu, svg_path, svg_note);
}

}  // namespace itasc::bench
