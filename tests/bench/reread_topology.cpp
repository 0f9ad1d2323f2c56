// Faces that OCCT's reader heals into another topology in a marked copy than in its cover
// (issue 5; lib/src/brep/heal_check.h predicts them at embed time): run it on a cover and on its
// marked copy. Faces are paired by their TopExp index (the reader transfers both files in the
// same order); each face whose edge count differs is printed with its index, its counts and its
// tolerance (the precision the reader healed it at).
//
// Usage: knotmark-reread-topology ORIGINAL MARKED   Exit 0 when every face has the same edge
// count, 1 when some differ, 2 when a file cannot be read.

#include <algorithm>
#include <cstdio>

#include <BRep_Tool.hxx>
#include <IFSelect_ReturnStatus.hxx>
#include <Message.hxx>
#include <Message_Messenger.hxx>
#include <Message_PrinterOStream.hxx>
#include <STEPControl_Controller.hxx>
#include <STEPControl_Reader.hxx>
#include <TopExp.hxx>
#include <TopTools_IndexedMapOfShape.hxx>
#include <TopoDS.hxx>

namespace {

bool read(const char* path, TopTools_IndexedMapOfShape& faces, int& edges) {
  STEPControl_Reader reader;
  if (reader.ReadFile(path) != IFSelect_RetDone) return false;
  reader.TransferRoots();
  const TopoDS_Shape shape = reader.OneShape();
  TopExp::MapShapes(shape, TopAbs_FACE, faces);
  TopTools_IndexedMapOfShape all;
  TopExp::MapShapes(shape, TopAbs_EDGE, all);
  edges = all.Extent();
  return true;
}

int edges_of(const TopoDS_Shape& face) {
  TopTools_IndexedMapOfShape e;
  TopExp::MapShapes(face, TopAbs_EDGE, e);
  return e.Extent();
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s ORIGINAL MARKED\n", argv[0]);
    return 2;
  }
  Message::DefaultMessenger()->RemovePrinters(STANDARD_TYPE(Message_PrinterOStream));
  STEPControl_Controller::Init();
  TopTools_IndexedMapOfShape f0, f1;
  int e0 = 0, e1 = 0;
  if (!read(argv[1], f0, e0) || !read(argv[2], f1, e1)) {
    std::fprintf(stderr, "a file cannot be read\n");
    return 2;
  }
  std::printf("faces %d -> %d, edges %d -> %d\n", f0.Extent(), f1.Extent(), e0, e1);
  double vmin = 1e300, emin = 1e300;
  for (int i = 1; i <= f0.Extent(); ++i) {
    TopTools_IndexedMapOfShape v, e;
    TopExp::MapShapes(f0(i), TopAbs_VERTEX, v);
    TopExp::MapShapes(f0(i), TopAbs_EDGE, e);
    for (int j = 1; j <= v.Extent(); ++j) vmin = std::min(vmin, BRep_Tool::Tolerance(TopoDS::Vertex(v(j))));
    for (int j = 1; j <= e.Extent(); ++j) emin = std::min(emin, BRep_Tool::Tolerance(TopoDS::Edge(e(j))));
  }
  std::printf("min vertex tolerance %g, min edge tolerance %g\n", vmin, emin);
  int differing = 0;
  for (int i = 1; i <= f0.Extent() && i <= f1.Extent(); ++i) {
    const int a = edges_of(f0(i)), b = edges_of(f1(i));
    if (a == b) continue;
    ++differing;
    std::printf("face %d: %d -> %d edges, tolerance %g\n", i, a, b, BRep_Tool::Tolerance(TopoDS::Face(f0(i))));
  }
  return differing == 0 && f0.Extent() == f1.Extent() ? 0 : 1;
}
