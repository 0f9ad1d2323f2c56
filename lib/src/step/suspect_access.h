#pragma once
// Internal to the file-level API (step/suspect.cpp, step/verify.cpp): what its parts see of a
// Suspect, and the option rules that embedding, extraction and verification share.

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

/// `options` with the codec's symbol size taken from the offset code: one knob for the bits per slot.
MarkOptions normalised(MarkOptions options);

}  // namespace knotmark
