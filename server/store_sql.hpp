#pragma once
// What the store's SQL shares between its files (store.cpp, store_refinement.cpp): job states
// named through JobState, never as strings of their own.
#include <initializer_list>
#include <string>

#include "job_state.hpp"
#include "sqlite.hpp"

namespace dilatancy::service::store_sql {

// A state as an SQL literal ('queued'), and a set of them ("('queued', 'running')"): the
// statements name states through JobState, and the text SQLite sees is the one it saw when
// they were spelled out (the same plans, jobs_queue and jobs_by_sweep serving them).
inline std::string sql_state(JobState s) {
  std::string out = "'";  // piecewise: "'" + a std::string trips a false -Wrestrict in GCC 12
  out += to_string(s);
  out += '\'';
  return out;
}
inline std::string sql_states(std::initializer_list<JobState> states) {
  std::string out;
  for (JobState s : states) out += (out.empty() ? "(" : ", ") + sql_state(s);
  return out + ")";
}
// The jobs still to run.
inline const std::string& unfinished() {
  static const std::string set = sql_states({JobState::queued, JobState::running});
  return set;
}

// The state in a column of a row; sql::Error for text that is no state.
inline JobState state_at(const sql::Statement& st, int column) {
  const std::string text = st.text(column);
  if (const auto s = parse_job_state(text)) return *s;
  throw sql::Error("jobs.state holds \"" + text + "\", which is no job state");
}

}  // namespace dilatancy::service::store_sql
