#pragma once
// The numbered SQL migrations of schema/migrations/, compiled in by CMake (migrations.cpp is
// generated from the .sql files), so the server binary carries the schema it expects.
#include <span>

namespace dilatancy::service {

struct Migration {
  int version;       // the file's number: 001_initial.sql → 1
  const char* name;  // the file name
  const char* sql;
};

std::span<const Migration> migrations();  // in version order

}  // namespace dilatancy::service
