// libFuzzer target: the Orocos .cpf reader, then the property check of every component type of
// the registry against what it read (types, ranges, sizes, choices, did-you-mean).
#include <cstddef>
#include <cstdint>
#include <sstream>

#include "itasc/core/diagnostic.hpp"
#include "itasc/runtime/properties.hpp"
#include "itasc/runtime/registry.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace itasc;
  const std::string_view in(reinterpret_cast<const char*>(data), size);
  Diagnostics diags;
  const auto src = runtime::parse_cpf(in, "fuzz.cpf", "app.itasc.robots[1].config[1]", diags);
  if (src) {
    runtime::SizeContext sizes;
    sizes.set("n_outputs", 6);
    sizes.set("n_joints", 7);
    for (const runtime::ComponentType& t : runtime::builtin_registry().types()) {
      Diagnostics d;
      (void)runtime::check_config(t.properties, std::span(&*src, 1), sizes, t.name,
                                  "app.itasc.robots[1]", d);
      diags.append(d);
    }
  }
  std::ostringstream sink;
  render_text(sink, diags);
  render_json(sink, diags);
  return 0;
}
