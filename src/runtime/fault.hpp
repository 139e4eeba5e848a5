// The engine's fault latch (not installed): the first failure of the control cycle, described
// once into a fixed buffer (no allocation on the cycle path), and the checks for NaN and inf at
// the places values are computed (generator outputs, controller outputs, the measurement).
#pragma once

#include <array>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <span>
#include <string_view>

#include "itasc/runtime/engine.hpp"

namespace itasc::runtime {

// "NaN", "inf", "-inf" (for messages about a value that is not finite).
inline const char* non_finite_name(double v) noexcept {
  if (std::isnan(v)) return "NaN";
  return v > 0 ? "inf" : "-inf";
}

// The index of the first entry that is not finite, -1 when all are.
inline int first_non_finite(std::span<const double> v) noexcept {
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v[i])) return static_cast<int>(i);
  }
  return -1;
}

struct FaultLatch {
  Fault fault;                   // what Engine::fault() shows (views into the buffers below)
  std::array<char, 96> name{};   // the entity's name
  std::array<char, 512> text{};  // the message

  bool active() const noexcept { return fault.active(); }
  // The status update() returns from the fault's cycle on: the cause's code, the message.
  Status status() const noexcept { return {fault.code, text.data(), fault.index}; }

  // Latches the first fault (later ones are ignored: the first is the cause). printf-style.
  [[gnu::format(printf, 7, 8)]] bool set(FaultSource source, StatusCode code,
                                         std::string_view entity, int index, double time,
                                         const char* fmt, ...) noexcept {
    if (active()) return false;
    const std::size_t n = std::min(entity.size(), name.size() - 1);
    std::copy_n(entity.data(), n, name.data());
    name[n] = '\0';
    va_list args;
    va_start(args, fmt);
    const int len = std::vsnprintf(text.data(), text.size(), fmt, args);
    va_end(args);
    const std::size_t used = len < 0 ? 0 : std::min(static_cast<std::size_t>(len), text.size() - 1);
    fault = Fault{source, code, std::string_view(name.data(), n),
                  index,  time, std::string_view(text.data(), used)};
    return true;
  }
};

}  // namespace itasc::runtime
