// The solid functions of the Python module (python/CMakeLists.txt): mass_properties, classify, warp, and the lattice
// authoring functions lattice_fit, drag and preserve_volume. Each does what its `ffd` command does
// (cli/commands/solid.cpp, warp.cpp, edit.cpp) and returns that command's --json report as a dict; where the
// command exits 3 the function raises ffd.InvalidResult with its message (and, for the edits, the report).
#include "module.hpp"

#include "ffd/io/solid/file.hpp"
#include "ffd/kernel/stages/bernstein/edit.hpp"
#include "ffd/kernel/stages/bernstein/lattice.hpp"
#include "ffd/report/edit.hpp"
#include "ffd/report/mass.hpp"
#include "ffd/report/warp.hpp"
#include "ffd/solids/core/validity.hpp"
#include "ffd/solids/mesh/edit.hpp"
#include "ffd/solids/mesh/repair.hpp"
#include "ffd/solids/mesh/solid.hpp"
#include "ffd/solids/mesh/warp.hpp"

#include <pybind11/stl.h>

#include <cmath>

namespace ffd::python {

namespace {

using kernel::Vec3;

/// Warnings of the readers (an extension that disagrees with the content, a repair) as Python warnings.
void warn_all(const std::vector<std::string>& warnings) {
  for (const std::string& w : warnings)
    if (PyErr_WarnEx(PyExc_UserWarning, w.c_str(), 1) != 0) throw py::error_already_set();
}

/// Exit 3 unless the stack is certified valid for the solid (the program's require_valid_for).
void require_valid_for(const solids::Solid& solid, const PyStack& s) {
  if (s.stack->empty()) return;
  solids::SolidValidity v;
  {
    py::gil_scoped_release release;
    v = solids::certify_for(*s.stack, &solid);
  }
  if (!v.valid()) throw Failure(3, s.label() + ": " + v.message(*s.stack));
}

const solids::MeshSolid& mesh_solid(const SolidArg& s, const std::string& what) {
  const auto* m = dynamic_cast<const solids::MeshSolid*>(s.solid.get());
  if (!m)
    throw py::value_error(what + " " + s.label() + ": the volume is kept exactly for a mesh solid (.stl .off .obj .ply .3mf "
                          ".amf or (V, F) arrays); convert a level set or an implicit solid first (ffd convert IN OUT.stl)");
  return *m;
}

py::object mass_properties(py::handle solid_obj, py::handle stack_obj, double density) {
  if (!(std::isfinite(density) && density > 0.0)) throw py::value_error("density must be a positive number");
  const SolidArg solid = solid_arg(solid_obj, "mass_properties: solid");
  const PyStack s = stack_arg(stack_obj, "mass_properties: stack");
  require_valid_for(*solid.solid, s);
  solids::MassOptions o;
  o.density = density;
  o.assume_valid = true;  // require_valid_for above
  solids::MassProperties p;
  {
    py::gil_scoped_release release;
    p = solid.solid->mass_properties(*s.stack, o);
  }
  // `ffd mass SOLID [--stack STACK] --json`.
  report::Json out = report::report_head("mass", solid.path, s.path, s.stack->units());
  out.update(report::mass_json(p));
  out["kind"] = std::string(solid.solid->kind());
  if (const auto* mesh = dynamic_cast<const solids::MeshSolid*>(solid.solid.get())) out["shells"] = mesh->shells();
  return to_python(out);
}

py::array_t<std::int8_t> classify(py::handle solid_obj, py::handle points, py::handle stack_obj, py::object tolerance) {
  const SolidArg solid = solid_arg(solid_obj, "classify: solid");
  const PyStack s = stack_arg(stack_obj, "classify: stack");
  const PointsArg p = points_arg(points, "classify: points");
  double tol = 1e-6 * solid.solid->bounds().diagonal();  // the program's default band, relative to the box diagonal
  if (!tolerance.is_none()) {
    tol = tolerance.cast<double>();
    if (!(std::isfinite(tol) && tol >= 0.0)) throw py::value_error("tolerance must be a number >= 0 (model units)");
  }
  require_valid_for(*solid.solid, s);
  py::array_t<std::int8_t> labels(static_cast<py::ssize_t>(p.n));
  auto* out = reinterpret_cast<solids::PointClass*>(labels.mutable_data());
  static_assert(sizeof(solids::PointClass) == sizeof(std::int8_t));
  {
    py::gil_scoped_release release;
    if (s.stack->empty())
      solid.solid->classify(p.data, p.n, tol, out);
    else
      solid.solid->classify_deformed(*s.stack, p.data, p.n, tol, out);
  }
  return labels;
}

py::tuple warp(py::handle V, py::handle F, py::handle stack_obj, double tolerance, std::size_t max_triangles,
               double max_seconds) {
  const SolidArg solid = solid_arg(py::make_tuple(V, F), "warp");
  const PyStack s = stack_arg(stack_obj, "warp: stack");
  if (!(std::isfinite(tolerance) && tolerance >= 0.0)) throw py::value_error("tolerance must be a number >= 0 (0: the default)");
  if (max_triangles == 0) throw py::value_error("max_triangles must be a positive integer");
  if (!(max_seconds > 0.0)) throw py::value_error("max_seconds must be a positive number");
  solids::WarpOptions o;
  o.tolerance = tolerance;
  o.max_triangles = max_triangles;
  o.max_seconds = max_seconds;
  solids::WarpResult r;
  {
    py::gil_scoped_release release;
    r = solids::warp_mesh(dynamic_cast<const solids::MeshSolid&>(*solid.solid), *s.stack, o);
  }
  const solids::WarpReport& rep = r.report;
  if (rep.status == solids::WarpStatus::TooManyTriangles)
    throw Failure(1, "warp: " + rep.message + "; raise max_triangles (now " + std::to_string(max_triangles) + ") or tolerance");
  if (rep.status == solids::WarpStatus::TimeLimit)
    throw Failure(1, "warp: " + rep.message + "; raise max_seconds (now " + report::format_double(max_seconds) + ")");
  if (!rep.ok()) throw Failure(3, s.label() + ": " + rep.message);
  // `ffd warp IN OUT --stack STACK --json` without files: input and output are null.
  report::Json j = report::mesh_warp_json({"", "", s.path, s.stack->units()}, rep);
  j["output"] = nullptr;
  py::array_t<double> Vo = new_points(r.mesh.vertices.size());
  double* vd = Vo.mutable_data();
  for (std::size_t i = 0; i < r.mesh.vertices.size(); ++i)
    for (int c = 0; c < 3; ++c) vd[3 * i + c] = r.mesh.vertices[i][c];
  py::array_t<std::int64_t> Fo({static_cast<py::ssize_t>(r.mesh.triangles.size()), py::ssize_t(3)});
  std::int64_t* fd = Fo.mutable_data();
  for (std::size_t i = 0; i < r.mesh.triangles.size(); ++i)
    for (int c = 0; c < 3; ++c) fd[3 * i + c] = r.mesh.triangles[i][c];
  return py::make_tuple(Vo, Fo, to_python(j));
}

PyStack lattice_fit(py::handle solid_obj, py::object degree, double margin) {
  if (!(std::isfinite(margin) && margin > 0.0))
    throw py::value_error("margin must be a positive number (a fraction of the solid's extent per side)");
  std::vector<int> d = degree.cast<std::vector<int>>();
  if (d.size() != 3) throw py::value_error("degree must be three integers (L, M, N)");
  for (int x : d)
    if (x < 1 || x > kernel::kMaxDegree)
      throw py::value_error("degree: each of L M N must be 1.." + std::to_string(kernel::kMaxDegree) + "; got " + std::to_string(x));
  const SolidArg solid = solid_arg(solid_obj, "lattice_fit: solid");
  const kernel::Box3 b = solid.solid->bounds();
  if (b.empty()) throw Failure(1, solid.label() + ": the solid is empty");
  // As `ffd lattice fit`: each side moves out by margin times the largest extent.
  const double pad = margin * (b.hi - b.lo).maxCoeff();
  auto st = std::make_shared<kernel::DeformationStack>();
  st->push_back(std::make_unique<kernel::BernsteinStage>(kernel::BernsteinLattice(
      kernel::Frame::axis_aligned(b.lo - Vec3::Constant(pad), b.hi + Vec3::Constant(pad)), {d[0], d[1], d[2]})));
  PyStack s;
  s.stack = std::move(st);
  return s;
}

/// The end of an edit, as the program's `finish` (cli/commands/edit.cpp): the whole move when its path is
/// certified, else t* with `clamp`; the result certified (with the solid when given); the report; InvalidResult when
/// nothing can be returned.
py::tuple finish(const PyStack& original, const kernel::EditResult& r, report::EditOutcome& out, const solids::Solid* solid,
                 const solids::TriangleMesh* mesh, const std::vector<kernel::DragPair>& pairs, bool clamp) {
  out.diameter = original.stack->stage(r.stage).diameter();
  std::optional<kernel::DeformationStack> written;
  {
    py::gil_scoped_release release;
    if (r.path.verdict == kernel::Verdict::Valid) {
      out.t_written = 1.0;
      written = r.stack;
    } else if (clamp && r.path.t_star > 0.0) {
      out.t_written = r.path.t_star;
      written = kernel::apply_move(*original.stack, r.stage, r.delta, r.path.t_star);
    }
    out.residual_max = kernel::drag_residual(written ? *written : r.stack, pairs);
    out.verdict = r.path.verdict;
    if (written) {
      out.validity = solids::certify_for(*written, solid);
      out.verdict = out.validity->verdict;
      if (mesh && *out.t_written != 1.0) out.volume_after = solids::MeshVolume(*mesh).volume(*written);
      if (mesh && *out.t_written == 1.0) out.volume_after = r.volume_after;
      if (!out.validity->valid()) out.t_written.reset();
    }
  }
  const kernel::DeformationStack& shown = written ? *written : r.stack;
  report::Json rep = report::edit_json(r, out, shown);
  if (!out.t_written) {
    std::string why;
    if (r.path.verdict != kernel::Verdict::Valid) {
      why = original.label() + ": the move is not certified (" + std::string(kernel::to_string(r.path.verdict)) + "): " + r.path.detail;
      if (r.path.t_star > 0.0 && !clamp) why += "; clamp=True returns the certified fraction t* = " + report::format_double(r.path.t_star);
    } else {
      why = original.label() + ": the edited stack is not certified: " + out.validity->message(shown);
    }
    throw Failure(3, why, rep);
  }
  PyStack result;
  result.stack = std::make_shared<kernel::DeformationStack>(std::move(*written));
  return py::make_tuple(result, to_python(rep));
}

kernel::EditOptions edit_options(int rest_layers) {
  if (rest_layers < -1 || rest_layers > kernel::kMaxDegree + 1)
    throw py::value_error("rest_layers must be -1 (the lattice's own) or 0.." + std::to_string(kernel::kMaxDegree + 1));
  kernel::EditOptions o;
  o.rest_layers = rest_layers;
  return o;
}

py::tuple drag(py::handle stack_obj, py::handle from, py::handle to, py::object stage, py::handle preserve_volume,
               py::handle solid_obj, int rest_layers, bool clamp) {
  const PyStack s = stack_arg(stack_obj, "drag: stack");
  const std::size_t st = lattice_stage(s, stage);
  const PointsArg f = points_arg(from, "drag: from_points"), t = points_arg(to, "drag: to_points");
  if (f.n != t.n)
    throw py::value_error("drag: " + std::to_string(f.n) + " from_points and " + std::to_string(t.n) +
                          " to_points: give one target for each point");
  if (f.n == 0) throw py::value_error("drag: nothing to drag: from_points is empty");
  std::vector<kernel::DragPair> pairs;
  for (std::size_t i = 0; i < f.n; ++i) {
    kernel::DragPair p{Vec3(f.data[3 * i], f.data[3 * i + 1], f.data[3 * i + 2]),
                       Vec3(t.data[3 * i], t.data[3 * i + 1], t.data[3 * i + 2]), "pair " + std::to_string(i + 1)};
    if (!p.from.allFinite() || !p.to.allFinite()) throw py::value_error("drag: from_points and to_points must be finite numbers");
    pairs.push_back(std::move(p));
  }
  if (!preserve_volume.is_none() && !solid_obj.is_none() && !preserve_volume.is(solid_obj))
    throw py::value_error("drag: solid and preserve_volume name different solids");
  const py::handle given = !preserve_volume.is_none() ? preserve_volume : solid_obj;
  SolidArg solid;
  const solids::TriangleMesh* mesh = nullptr;
  if (!given.is_none()) {
    solid = solid_arg(given, "drag: solid");
    if (!preserve_volume.is_none()) mesh = &mesh_solid(solid, "drag: preserve_volume").mesh();
  }
  const kernel::EditOptions o = edit_options(rest_layers);
  kernel::EditResult r;
  {
    py::gil_scoped_release release;
    std::optional<solids::MeshVolume> volume;
    if (mesh) volume.emplace(*mesh);
    r = kernel::drag(*s.stack, st, pairs, volume ? &*volume : nullptr, o);
  }
  report::EditOutcome out;
  out.command = "drag";
  out.stack_path = s.path;
  out.solid_path = solid.path;
  out.pairs = pairs.size();
  return finish(s, r, out, solid.solid.get(), mesh, pairs, clamp);
}

py::tuple preserve_volume(py::handle stack_obj, py::handle solid_obj, py::object target, py::object stage, int rest_layers) {
  const PyStack s = stack_arg(stack_obj, "preserve_volume: stack");
  const std::size_t st = lattice_stage(s, stage);
  std::optional<double> tv;
  if (!target.is_none()) {
    tv = target.cast<double>();
    if (!(std::isfinite(*tv) && *tv > 0.0)) throw py::value_error("preserve_volume: target must be a positive volume");
  }
  const SolidArg solid = solid_arg(solid_obj, "preserve_volume: solid");
  const solids::TriangleMesh& mesh = mesh_solid(solid, "preserve_volume: solid").mesh();
  const kernel::EditOptions o = edit_options(rest_layers);
  kernel::EditResult r;
  {
    py::gil_scoped_release release;
    const solids::MeshVolume volume(mesh);
    r = kernel::preserve_volume(*s.stack, st, volume, tv, o);
  }
  report::EditOutcome out;
  out.command = "preserve-volume";
  out.stack_path = s.path;
  out.solid_path = solid.path;
  return finish(s, r, out, solid.solid.get(), &mesh, {}, false);
}

}  // namespace

SolidArg solid_arg(py::handle obj, const std::string& what) {
  SolidArg out;
  if (py::isinstance<py::str>(obj) || py::hasattr(obj, "__fspath__")) {
    out.path = py::module_::import("os").attr("fspath")(obj).cast<std::string>();
    std::vector<std::string> warnings;
    {
      py::gil_scoped_release release;
      io::SolidLoadOptions o;
      o.warnings = &warnings;
      out.solid = io::load_solid(out.path, o);
    }
    warn_all(warnings);
    return out;
  }
  if (!(py::isinstance<py::tuple>(obj) || py::isinstance<py::list>(obj)) || py::len(obj) != 2)
    throw py::type_error(what + " must be a file path or a tuple (V, F) of an (N, 3) vertex and an (M, 3) face array");
  const py::sequence seq = py::reinterpret_borrow<py::sequence>(obj);
  const PointsArg V = points_arg(seq[0], what + ": V");
  solids::PolygonSoup soup;
  soup.points.resize(V.n);
  for (std::size_t i = 0; i < V.n; ++i) soup.points[i] = Vec3(V.data[3 * i], V.data[3 * i + 1], V.data[3 * i + 2]);
  for (const auto& f : faces_arg(seq[1], V.n, what + ": F")) soup.polygons.push_back({f[0], f[1], f[2]});
  if (soup.polygons.empty()) throw Failure(1, what + ": empty mesh: F holds no faces");
  solids::MeshRepairResult r;
  {
    py::gil_scoped_release release;
    r = solids::repair_polygon_soup(std::move(soup));
  }
  if (!r.ok()) {
    // The messages of the mesh readers (io/mesh/src/read.cpp), for arrays instead of a file.
    std::string msg;
    switch (r.report.status) {
      case solids::MeshRepairStatus::Empty: msg = "empty mesh: " + r.report.problem; break;
      case solids::MeshRepairStatus::NonManifold: msg = "not a 2-manifold solid: " + r.report.problem; break;
      case solids::MeshRepairStatus::SelfIntersecting:
        msg = r.report.problem + " (a self-intersecting mesh is not a valid solid)";
        break;
      default: msg = r.report.problem; break;
    }
    throw Failure(1, what + " (V, F): " + msg);
  }
  warn_all(r.report.warnings);
  out.solid = std::make_unique<solids::MeshSolid>(std::move(r.mesh), r.report.shells);
  return out;
}

void register_solids(py::module_& m) {
  m.def("mass_properties", &mass_properties, py::arg("solid"), py::arg("stack") = py::none(), py::arg("density") = 1.0,
        "Volume, mass, centroid, inertia (about the centroid), principal moments and axes of the deformed solid: the "
        "dict `ffd mass SOLID --stack STACK --json` prints. `solid`: a file path or (V, F); `stack`: an ffd.Stack, a "
        "stack file or None.");
  m.def("classify", &classify, py::arg("solid"), py::arg("points"), py::arg("stack") = py::none(),
        py::arg("tolerance") = py::none(),
        "Labels of points of the deformed solid, int8: ffd.INSIDE, ffd.OUTSIDE or ffd.BOUNDARY (within `tolerance`, "
        "model units; default 1e-6 of the solid's box diagonal).");
  m.attr("INSIDE") = 0;
  m.attr("OUTSIDE") = 1;
  m.attr("BOUNDARY") = 2;
  m.attr("CLASS_NAMES") = py::make_tuple("inside", "outside", "boundary");
  m.def("warp", &warp, py::arg("V"), py::arg("F"), py::arg("stack"), py::kw_only(), py::arg("tolerance") = 0.0,
        py::arg("max_triangles") = solids::WarpOptions().max_triangles, py::arg("max_seconds") = 60.0,
        "The deformed mesh refined to the chordal tolerance (0: 1e-3 of its box diagonal) and checked closed, "
        "2-manifold, outward and free of self-intersections: (V', F', report), the report as `ffd warp --json`.");
  m.def("lattice_fit", &lattice_fit, py::arg("solid"), py::arg("degree") = py::make_tuple(3, 3, 3), py::arg("margin") = 0.1,
        "A one-stage stack whose undeformed lattice box encloses the solid (`ffd lattice fit`).");
  m.def("drag", &drag, py::arg("stack"), py::arg("from_points"), py::arg("to_points"), py::kw_only(),
        py::arg("stage") = py::none(), py::arg("preserve_volume") = py::none(), py::arg("solid") = py::none(),
        py::arg("rest_layers") = -1, py::arg("clamp") = false,
        "Moves points of the solid to targets by the least-norm change of a lattice's free control points, certified "
        "as a path (`ffd lattice drag`): (new Stack, report). ffd.InvalidResult (with .report) when the move folds "
        "and clamp is False.");
  m.def("preserve_volume", &preserve_volume, py::arg("stack"), py::arg("solid"), py::kw_only(), py::arg("target") = py::none(),
        py::arg("stage") = py::none(), py::arg("rest_layers") = -1,
        "The exact volume of the deformed mesh solid back to its undeformed value or `target` (`ffd lattice "
        "preserve-volume`): (new Stack, report).");
}

}  // namespace ffd::python
