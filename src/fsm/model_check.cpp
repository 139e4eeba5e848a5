#include "itasc/fsm/model_check.hpp"

#include <algorithm>

#include "itasc/core/source.hpp"
#include "itasc/fsm/host.hpp"

namespace itasc::fsm {

void check_files(std::span<const std::string> paths, Diagnostics& diags) {
  std::vector<std::string> files;
  for (const std::string& p : paths) {
    if (std::find(files.begin(), files.end(), p) == files.end()) files.push_back(p);
  }
  if (files.empty()) return;
  auto make_host = [&files]() {
    auto host = std::make_unique<FsmHost>(parent_dir(files[0]).empty() ? "." : parent_dir(files[0]));
    for (const std::string& f : files) host->sandbox().add_root(parent_dir(f).empty() ? "." : parent_dir(f));
    return host;
  };
  // First: what every file raises (and declares as sent to it).
  ChartLoadOptions quiet;
  quiet.warn_unraised_events = false;
  std::vector<std::string> raised;
  {
    auto host = make_host();
    for (const std::string& f : files) {
      Diagnostics scratch;
      if (auto c = host->load(f, scratch, quiet)) {
        for (const auto* list : {&c->model().raised_events, &c->model().external_events}) {
          raised.insert(raised.end(), list->begin(), list->end());
        }
      }
    }
  }
  // Then the real check, with all of it known.
  ChartLoadOptions options;
  options.external_events = raised;
  auto host = make_host();
  for (const std::string& f : files) host->load(f, diags, options);
}

void check_model_fsms(const model::Model& m, Diagnostics& diags) {
  std::vector<std::string> files;
  auto add = [&files](const model::Level& l) {
    if (l.fsm && !l.fsm->file.empty()) files.push_back(l.fsm->file);
  };
  add(m.application);
  add(m.itasc);
  for (const model::Task& t : m.tasks) add(t);
  check_files(files, diags);
}

model::VerificationPass verification_pass() { return {"fsm", check_model_fsms}; }

}  // namespace itasc::fsm
