#pragma once
// STEP write (17 significant digits, the only float format that reads back exactly) and read of
// shapes built or marked in a test, with plain OCCT (support library knotmark_test_support_occt).

#include <TopoDS_Shape.hxx>

#include <string>

namespace knotmark::test_support {

void silence_occt();
/// Writes with "%#.17G", zero suppression off, no range format. Returns false on any failure.
bool write_step_exact(const TopoDS_Shape& shape, const std::string& path);
/// Reads and transfers all roots; a null shape on failure.
TopoDS_Shape read_step(const std::string& path);

}  // namespace knotmark::test_support
