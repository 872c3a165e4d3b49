#pragma once
// What the pair-loop and sweep tests share: the two contact laws they run, and a state with its
// settings, ready for the pair loop as the stepper leaves them at a step's start.
#include <dilatancy/contact.hpp>
#include <dilatancy/laws/laws.hpp>
#include <dilatancy/simulation.hpp>
#include <dilatancy/state.hpp>

namespace dilatancy::testing {

using Frictional = Contact<NormalLinearDashpot, TangentialCundallStrack>;
using Frictionless = Contact<NormalLinearDashpot, TangentialNone>;

struct PreparedStep {
  State state;
  StepSettings settings;
};

}  // namespace dilatancy::testing
