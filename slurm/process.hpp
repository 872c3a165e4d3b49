#pragma once
// Running a program with an argument vector (fork + execve, no shell), its output captured,
// its run bounded: the launcher's only way to talk to sbatch, squeue, scontrol and scancel.
// The child's environment and the PATH search are prepared before the fork (the server calls
// this from its HTTP threads), so only system calls run between fork and exec.
#include <string>
#include <vector>

namespace dilatancy::slurm {

struct ProgramRun {
  int exit_code = -1;     // the program's exit status; -1 when it did not exit normally
  bool started = true;    // false: the exec failed (the program is not installed)
  bool timed_out = false; // killed after the timeout
  std::string out, err;
};

// `argv[0]` is looked up in PATH. `drop_env` names variables removed from the child's
// environment (the token never reaches Slurm's copy of the job's environment).
ProgramRun run_program(const std::vector<std::string>& argv, double timeout_s,
                       const std::vector<std::string>& drop_env = {});

}  // namespace dilatancy::slurm
