#include "knotmark/result.h"

namespace knotmark {

const char* to_string(Errc code) noexcept {
  switch (code) {
    case Errc::invalid_argument: return "invalid argument";
    case Errc::closed_direction: return "closed direction";
    case Errc::map_not_increasing: return "map not increasing";
    case Errc::pole_in_domain: return "pole in domain";
    case Errc::offset_out_of_range: return "offset out of range";
    case Errc::degree_zero: return "degree zero";
    case Errc::too_few_knots: return "too few knots";
    case Errc::not_mobius_image: return "not a Mobius image";
    case Errc::ambiguous_frame: return "ambiguous frame";
    case Errc::not_placement_move: return "not a placement move";
    case Errc::io_error: return "I/O error";
    case Errc::write_failed: return "write failed";
    case Errc::parse_error: return "parse error";
    case Errc::no_shape: return "no shape";
    case Errc::no_capacity: return "no capacity";
    case Errc::message_too_long: return "message too long";
    case Errc::low_redundancy: return "redundancy too low";
    case Errc::no_valid_mark: return "no valid mark";
    case Errc::verification_failed: return "verification failed";
    case Errc::internal: return "internal error";
  }
  return "unknown error";
}

}  // namespace knotmark
