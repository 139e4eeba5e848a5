// The event bus between the charts of the three levels.
#include <algorithm>

#include "itasc/fsm/host.hpp"

namespace itasc::fsm {

std::string_view level_name(ChartLevel l) {
  switch (l) {
    case ChartLevel::Application: return "application";
    case ChartLevel::Itasc: return "itasc";
    case ChartLevel::Task: return "task";
  }
  return "?";
}

void EventBus::attach(Chart& chart, ChartLevel level, std::string name) {
  detach(chart);
  members_.push_back({&chart, level, std::move(name)});
  std::stable_sort(members_.begin(), members_.end(),
                   [](const Member& a, const Member& b) { return a.level < b.level; });
}

void EventBus::detach(const Chart& chart) {
  members_.erase(std::remove_if(members_.begin(), members_.end(),
                                [&](const Member& m) { return m.chart == &chart; }),
                 members_.end());
}

std::vector<std::string> EventBus::target_names() const {
  std::vector<std::string> out{"application", "itasc", "tasks", "all", "self"};
  for (const Member& m : members_) {
    if (std::find(out.begin(), out.end(), m.name) == out.end()) out.push_back(m.name);
  }
  return out;
}

RaiseStatus EventBus::raise(std::string_view event, std::string_view target, const Chart* from) {
  bool any = false;
  auto deliver = [&](const Member& m) {
    m.chart->send_event(event);
    any = true;
    if (on_deliver) on_deliver(event, m.name);
  };
  if (target.empty() || target == "self") {
    for (const Member& m : members_) {
      if (m.chart == from) deliver(m);
    }
    return any ? RaiseStatus::Delivered : RaiseStatus::UnknownTarget;
  }
  for (const Member& m : members_) {
    const bool match = target == "all" || m.name == target ||
                       (target == "application" && m.level == ChartLevel::Application) ||
                       (target == "itasc" && m.level == ChartLevel::Itasc) ||
                       ((target == "tasks" || target == "task") && m.level == ChartLevel::Task);
    if (match) deliver(m);
  }
  // "tasks" with no task charts is fine: a model may coordinate no task by a chart.
  if (!any && (target == "tasks" || target == "all")) return RaiseStatus::Delivered;
  return any ? RaiseStatus::Delivered : RaiseStatus::UnknownTarget;
}

void EventBus::install(FsmHost& host) {
  host.register_function("itasc.raise", [this](const HostCall& call) {
    if (call.args.empty() || !std::holds_alternative<std::string_view>(call.args[0])) {
      return HostReply::fail("expects an event name (a string) as its first argument");
    }
    const std::string_view event = std::get<std::string_view>(call.args[0]);
    std::string_view target;
    if (call.args.size() > 1) {
      if (!std::holds_alternative<std::string_view>(call.args[1])) {
        return HostReply::fail("expects a target (a string: a level or a chart name) as its second "
                               "argument");
      }
      target = std::get<std::string_view>(call.args[1]);
    }
    if (raise(event, target, call.chart) == RaiseStatus::UnknownTarget) {
      std::string known;
      for (const std::string& n : target_names()) known += (known.empty() ? "" : ", ") + n;
      return HostReply::fail("unknown target '" + std::string(target) + "' for event '" +
                             std::string(event) + "' (known: " + known + ")");
    }
    return HostReply::ok();
  });
}

StepStatus EventBus::start_all() {
  StepStatus worst = StepStatus::Idle;
  for (auto it = members_.rbegin(); it != members_.rend(); ++it) {
    if (it->chart->started()) continue;
    const StepResult r = it->chart->step(1);
    if (r.status != StepStatus::Idle && r.status != StepStatus::Busy) worst = r.status;
  }
  return worst;
}

StepStatus EventBus::run_all(int max_rounds) {
  StepStatus worst = start_all();
  for (int round = 0; round < max_rounds; ++round) {
    for (const Member& m : members_) {
      // After the first round only charts with events: a doo runs once per call.
      if (round > 0 && m.chart->queued_events().empty()) continue;
      const StepResult r = m.chart->run();
      if (r.status != StepStatus::Idle && r.status != StepStatus::Busy) worst = r.status;
    }
    // Settled when no chart has events waiting (a doo that yielded idle waits for the next call).
    bool queued = false;
    for (const Member& m : members_) queued = queued || !m.chart->queued_events().empty();
    if (!queued) return worst;
  }
  return worst == StepStatus::Idle ? StepStatus::StepLimit : worst;
}

}  // namespace itasc::fsm
