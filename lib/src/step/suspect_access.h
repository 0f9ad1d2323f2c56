#pragma once
// Internal to the file-level API (step/suspect.cpp, step/verify.cpp): what its parts see of a
// Suspect.

#include <TopoDS_Shape.hxx>

#include "knotmark/knotmark.h"
#include "step/occt_reader.h"

namespace knotmark {

/// The Suspect's OCCT read, for the library's own code (a friend of Suspect).
struct SuspectAccess {
  static Result<Suspect> make(step::ReadModel read);
  static const TopoDS_Shape& shape(const Suspect& s);
  static const step::ReadModel& read(const Suspect& s);
};

}  // namespace knotmark
