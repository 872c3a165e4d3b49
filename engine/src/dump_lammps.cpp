// LAMMPS text dumps (dump.hpp): `dump custom` for the disks, `dump local` for the contacts,
// as LAMMPS itself writes them, so that read_dump and OVITO read them as LAMMPS's own.
#include "dilatancy/dump.hpp"

namespace dilatancy {

namespace {

void add(std::string& out, double v) {
  out += format_number(v);
}

void add(std::string& out, unsigned long long v) { out += std::to_string(v); }

// UNITS, TIME, TIMESTEP: the items LAMMPS writes first with `dump_modify units yes time yes`.
void header(std::string& out, const Frame& f) {
  out += "ITEM: UNITS\nlj\nITEM: TIME\n";
  add(out, f.time);
  out += "\nITEM: TIMESTEP\n" + std::to_string(f.step) + "\n";
}

// x periodic; y periodic without walls, fixed between them; z periodic (2D, LAMMPS's −0.5 … 0.5).
void box(std::string& out, const Frame& f) {
  out += f.periodic_y ? "ITEM: BOX BOUNDS pp pp pp\n0 " : "ITEM: BOX BOUNDS pp ff pp\n0 ";
  add(out, f.lx);
  out += '\n';
  add(out, f.y_lo());
  out += ' ';
  add(out, f.y_hi());
  out += "\n-0.5 0.5\n";
}

}  // namespace

void append_lammps_atoms(std::string& out, const Frame& f) {
  header(out, f);
  out += "ITEM: NUMBER OF ATOMS\n" + std::to_string(f.disks.size()) + "\n";
  box(out, f);
  // No z columns: LAMMPS's read_dump refuses z fields in 2D, and OVITO takes a dump without
  // a z column for a 2D system.
  out += "ITEM: ATOMS id type x y vx vy radius omegaz fx fy tqz\n";
  for (const FrameDisk& d : f.disks) {
    add(out, static_cast<unsigned long long>(d.id));
    out += ' ';
    out += std::to_string(static_cast<int>(d.kind));
    for (double v : {d.x, d.y, d.vx, d.vy, d.diameter / 2, d.omega, d.fx, d.fy, d.torque}) {
      out += ' ';
      add(out, v);
    }
    out += '\n';
  }
}

void append_lammps_local(std::string& out, const Frame& f) {
  header(out, f);
  out += "ITEM: NUMBER OF ENTRIES\n" + std::to_string(f.contacts.size()) + "\n";
  box(out, f);
  out += "ITEM: ENTRIES index id1 id2 fn ft sliding\n";
  unsigned long long index = 0;
  for (const FrameContact& c : f.contacts) {
    add(out, ++index);
    out += ' ';
    add(out, static_cast<unsigned long long>(f.disks[c.i].id));
    out += ' ';
    add(out, static_cast<unsigned long long>(f.disks[c.j].id));
    out += ' ';
    add(out, c.normal);
    out += ' ';
    add(out, c.tangential);
    out += c.sliding ? " 1\n" : " 0\n";
  }
}

}  // namespace dilatancy
