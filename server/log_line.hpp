#pragma once
// The server's log lines on stderr: "2026-12-17T18:40:01.234Z dilatancy-server: message", one
// write per line (stdio locks stderr for the call, so lines from different threads never
// interleave). The stamp is UTC, ISO 8601 with milliseconds, so the lines of a server and of
// its workers (worker/log.cpp writes the same stamp) sort and merge by time.
#include <string>

namespace dilatancy::service {

// The current time as "YYYY-MM-DDTHH:MM:SS.mmmZ" (UTC).
std::string log_stamp();

// Writes "<log_stamp()> dilatancy-server: <printf(fmt, ...)>\n" to stderr in one call. A
// trailing newline in `fmt` is not doubled.
void log_line(const char* fmt, ...) __attribute__((format(printf, 1, 2)));

}  // namespace dilatancy::service
