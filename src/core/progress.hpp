#pragma once
// A progress line for a whole job (a report: every model's cross-validation and the ablation), with
// an estimate of the time left, on stderr through log::progress (so quiet under -q and when stderr is
// not a terminal). The job opens a Task with its units of work (e.g. all folds it will run); the work
// inside reports each unit done, whichever thread it runs on. Without an open Task the work shows a
// line of its own (run_folds: one cross-validation's folds).
#include <string>

namespace volperf::progress {

class Task {
 public:
  // `title` starts the line (e.g. "report logo"); `units`: the work the job expects in all. A Task
  // opened while another is open leaves that one in charge.
  Task(std::string title, double units);
  ~Task();
  Task(const Task&) = delete;
  Task& operator=(const Task&) = delete;
  // What runs now (e.g. "nearest-gpu, model 3/8"), and what each of its units counts for (a stage of
  // many cheap units, e.g. the ablation's fixed-feature cross-validations, counts less per unit).
  void stage(const std::string& label, double unit = 1);

 private:
  bool owner_ = false;
};

// Whether a Task is open.
bool active();
// One unit of the open Task done; `detail` says where the stage is (e.g. "fold 40/200"). The line
// shows once the Task has run over a second, at most ten times a second. Thread-safe.
void advance(const std::string& detail);

// "12 s", "3.5 min": an estimate's precision.
std::string duration_text(double seconds);

}  // namespace volperf::progress
