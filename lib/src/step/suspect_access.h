#pragma once
// Internal to the file-level API (step/suspect.cpp, step/verify.cpp): what its parts see of a
// Suspect, and the option rules that embedding, extraction and verification share.

#include <cstddef>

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

/// At most this many equally good registrations of a moved symmetric suspect are tried (each is
/// one more MAC check: the chance of a false mark stays ~8·2^-64).
inline constexpr std::size_t max_registration_choices = 8;

/// `record` with its unmarked nets (record format 3) appended as primitives without slots, so
/// that verify's matcher pairs them like the slotted ones (verify.cpp).
CoverRecord with_unmarked_nets(const CoverRecord& record);

}  // namespace knotmark
