// A program of a user's, built against an installed itasc: loads a model with every check
// `itasc check` makes and says what it found. `consumer app.lua` exits 0 when the model loads.
#include <iostream>

#include <itasc/itasc.hpp>

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: consumer app.lua\n";
    return 2;
  }
  itasc::Diagnostics diags;
  const std::optional<itasc::model::Model> app = itasc::load(argv[1], {}, diags);
  itasc::render_text(std::cout, diags);
  if (!app) return 1;
  std::cout << "loaded " << app->application.name << ": " << app->robots.size() << " robot(s), "
            << app->tasks.size() << " task(s), solver " << app->solver.type << "\n";
  return 0;
}
