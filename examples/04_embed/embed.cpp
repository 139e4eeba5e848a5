// The engine in your own control loop: load (every check `itasc check` makes), deploy, then
// start(measured) and, each period, update(measured, command). The robot I/O is yours; here the
// model's own Driver (itasc::SimulationDriver, the drawer application of 02_open_drawer) stands
// in for it: replace read() and write() with your robot's.
//
//   embed [app.lua [q.csv]]   runs the application to its end; q.csv: every cycle's joints
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>

#include <itasc/itasc.hpp>

using namespace itasc;

int main(int argc, char** argv) {
  const std::string file = argc > 1 ? argv[1] : "../02_open_drawer/app.lua";
  Diagnostics diags;
  const std::optional<model::Model> app = load(file, {}, diags);
  std::unique_ptr<runtime::Engine> engine =
      app ? runtime::Engine::deploy(*app, {}, diags) : nullptr;
  std::unique_ptr<runtime::Driver> robot = engine ? runtime::make_driver(*engine, diags) : nullptr;
  runtime::Measured measured = engine ? engine->make_measured() : runtime::Measured{};
  runtime::Command command = engine ? engine->make_command() : runtime::Command{};
  if (!robot || !robot->open(measured, diags)) {
    render_text(std::cerr, diags);
    return 1;
  }
  engine->connect(robot.get());  // the statecharts' e_grasp reaches the gripper, e_grasped back

  std::FILE* log = argc > 2 ? std::fopen(argv[2], "w") : nullptr;
  auto record = [&](long row) {  // the joints as `itasc run --log` writes them
    if (!log) return;
    if (row == 0) {
      std::fprintf(log, "time");
      for (const std::string& j : engine->joint_names()) std::fprintf(log, ",q[%s]", j.c_str());
      std::fprintf(log, "\n");
    }
    std::fprintf(log, "%.17g", engine->time());
    for (double q : engine->q()) std::fprintf(log, ",%.17g", q);
    std::fprintf(log, "\n");
  };

  // Your loop: read the robot, update, write the command, until the application ends.
  runtime::Status s = engine->start(measured);
  long cycles = 0;
  record(cycles);
  while (s.code == runtime::StatusCode::Working && robot->read(measured).ok()) {
    s = engine->update(measured, command);
    // After a fault too: update() made the command zero, the robot must get it.
    if (!robot->write(command, engine->driver_view()).ok() || s.failed()) break;
    record(++cycles);
  }
  robot->close();
  if (log) std::fclose(log);

  std::cout << app->application.name << ": " << runtime::status_name(s.code)
            << (*s.reason != 0 ? ": " : "") << s.reason << " in " << engine->final_state()
            << " at t = " << engine->time() << " s after " << cycles << " cycles\n";
  return engine->completed() ? 0 : 1;
}
