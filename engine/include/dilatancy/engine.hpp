#pragma once
// dilatancy engine: 2D discrete-element simulation of frictional disks between particle walls
// at constant pressure under oscillatory shear (Ishima & Hayakawa, EPJ Web Conf. 249, 2021).
//
// Units: d0 = m0 = kn = 1 throughout — lengths in the largest diameter d0, masses in its mass
// m0, forces per length in the normal stiffness kn, so times are in sqrt(m0/kn) and the
// pressure P is the paper's P̂ = P/kn.
#include "dilatancy/contacts.hpp"
#include "dilatancy/errors.hpp"
#include "dilatancy/params.hpp"
#include "dilatancy/protocol.hpp"
#include "dilatancy/scene.hpp"
#include "dilatancy/simulation.hpp"
#include "dilatancy/version.hpp"
