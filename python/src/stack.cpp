// ffd.Stack (python/CMakeLists.txt): stack files, building and editing lattices in code, the batch map, inverse
// and Jacobian on NumPy arrays, and the certificate as the dict `ffd check --json` prints.
//
// Batches go to the kernel's own batch calls (DeformationStack::map / inverse: vectorised, TBB-parallel) on the
// caller's memory when it is a C-contiguous float64 array, with the GIL released; the stack is an immutable snapshot
// (module.hpp), so an edit from another thread never changes the stack a running batch reads.
#include "module.hpp"

#include "ffd/io/stack/file.hpp"
#include "ffd/io/solid/file.hpp"
#include "ffd/kernel/stages/bernstein/edit.hpp"
#include "ffd/kernel/stages/bernstein/lattice.hpp"
#include "ffd/report/certificate.hpp"
#include "ffd/solids/core/validity.hpp"

#include <pybind11/stl.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <chrono>
#include <cmath>
#include <limits>

namespace ffd::python {

namespace {

using kernel::Vec3;

std::string fspath(py::handle obj) { return py::module_::import("os").attr("fspath")(obj).cast<std::string>(); }

}  // namespace

std::size_t lattice_stage(const PyStack& s, py::object stage) {
  const kernel::DeformationStack& st = *s.stack;
  if (!stage.is_none()) {
    const long given = stage.cast<long>();
    if (given < 0 || static_cast<std::size_t>(given) >= st.size())
      throw py::index_error("stage " + std::to_string(given) + ": " + s.label() + " has " + std::to_string(st.size()) +
                            (st.size() == 1 ? " stage" : " stages") + ", numbered from 0");
    if (st.stage(static_cast<std::size_t>(given)).type() != "bernstein")
      throw py::value_error("stage " + std::to_string(given) + " of " + s.label() + " is a " +
                            std::string(st.stage(static_cast<std::size_t>(given)).type()) +
                            " stage; only a bernstein lattice has control points to edit");
    return static_cast<std::size_t>(given);
  }
  std::vector<std::size_t> lattices;
  for (std::size_t i = 0; i < st.size(); ++i)
    if (st.stage(i).type() == "bernstein") lattices.push_back(i);
  if (lattices.size() == 1) return lattices[0];
  if (lattices.empty()) throw py::value_error(s.label() + " has no bernstein lattice stage to edit");
  std::string list;
  for (std::size_t i : lattices) list += (list.empty() ? "" : ", ") + std::to_string(i);
  throw py::value_error(s.label() + " has " + std::to_string(lattices.size()) + " lattice stages (" + list +
                        "); choose one with stage=");
}

namespace {

const kernel::BernsteinLattice& lattice_of(const PyStack& s, std::size_t i) {
  return dynamic_cast<const kernel::BernsteinStage&>(s.stack->stage(i)).lattice();
}

/// The stack with stage `i`'s lattice replaced (copy on write).
void replace_lattice(PyStack& s, std::size_t i, kernel::BernsteinLattice lattice) {
  auto copy = std::make_shared<kernel::DeformationStack>(*s.stack);
  dynamic_cast<kernel::BernsteinStage&>(copy->stage(i)).set_lattice(std::move(lattice));
  s.stack = std::move(copy);
}

Vec3 vec3_arg(py::handle obj, const std::string& what) {
  std::vector<double> v;
  try {
    v = obj.cast<std::vector<double>>();
  } catch (const py::cast_error&) {
    throw py::value_error(what + " must be three numbers");
  }
  if (v.size() != 3) throw py::value_error(what + " must be three numbers; got " + std::to_string(v.size()));
  return Vec3(v[0], v[1], v[2]);
}

kernel::Degree degree_arg(py::handle obj) {
  std::vector<int> d;
  try {
    d = obj.cast<std::vector<int>>();
  } catch (const py::cast_error&) {
    throw py::value_error("degree must be three integers (L, M, N)");
  }
  if (d.size() != 3) throw py::value_error("degree must be three integers (L, M, N); got " + std::to_string(d.size()));
  for (int x : d)
    if (x < 1 || x > kernel::kMaxDegree)
      throw py::value_error("degree: each of L M N must be 1.." + std::to_string(kernel::kMaxDegree) + "; got " + std::to_string(x));
  return {d[0], d[1], d[2]};
}

/// One stage's description: index, type, name, global and, for a lattice, its frame and degree.
report::Json stage_json(const kernel::DeformationStack& st, std::size_t i) {
  const kernel::Stage& s = st.stage(i);
  report::Json j;
  j["index"] = i;
  j["type"] = std::string(s.type());
  j["name"] = s.name();
  j["global"] = s.is_global();
  if (const auto* bs = dynamic_cast<const kernel::BernsteinStage*>(&s)) {
    const kernel::Frame& f = bs->lattice().frame();
    j["origin"] = report::vec_json(f.origin());
    j["axes"] = report::Json::array({report::vec_json(f.axes().col(0)), report::vec_json(f.axes().col(1)),
                                     report::vec_json(f.axes().col(2))});
    j["degree"] = bs->lattice().degree();
    j["control_points"] = bs->lattice().num_control_points();
  }
  return j;
}

py::array_t<double> points_array(const std::vector<Vec3>& v) {
  py::array_t<double> a = new_points(v.size());
  double* d = a.mutable_data();
  for (std::size_t i = 0; i < v.size(); ++i)
    for (int c = 0; c < 3; ++c) d[3 * i + c] = v[i][c];
  return a;
}

py::object certify(const PyStack& s, py::handle solid_obj, int effort) {
  if (effort < 1 || effort > 1024) throw py::value_error("effort must be 1..1024");
  SolidArg solid;
  if (!solid_obj.is_none()) solid = solid_arg(solid_obj, "certify: solid");
  kernel::CertifyOptions co;
  // As `ffd check --effort K`: K times the budgets, two more halvings per doubling.
  co.max_boxes *= effort;
  co.max_patch_pairs *= effort;
  co.max_depth += 2 * static_cast<int>(std::floor(std::log2(double(effort))));
  const auto stack = s.stack;
  solids::SolidValidity validity;
  {
    py::gil_scoped_release release;
    validity = solids::certify_for(*stack, solid.solid.get(), co);
  }
  report::Json out = report::report_head("check", s.path, s.path, stack->units());
  out.update(report::certificate_json(*stack, validity, s.path, solid.path));
  return to_python(out);
}

}  // namespace

PyStack stack_arg(py::handle obj, const std::string& what) {
  if (obj.is_none()) return PyStack{};
  if (py::isinstance<PyStack>(obj)) return obj.cast<PyStack>();
  if (py::isinstance<py::str>(obj) || py::hasattr(obj, "__fspath__")) {
    PyStack s;
    s.path = fspath(obj);
    py::gil_scoped_release release;
    s.stack = std::make_shared<kernel::DeformationStack>(io::read_stack(s.path));
    return s;
  }
  throw py::type_error(what + " must be an ffd.Stack or the path of a stack file");
}

void register_stack(py::module_& m) {
  py::class_<PyStack, std::shared_ptr<PyStack>> c(m, "Stack", R"(A deformation stack F = F_k o ... o F_1 (docs/design.md §1).

Stack() is empty (the identity); Stack.load(path) reads a stack file (docs/stack-format.md). Points are (N, 3)
float64 arrays in model units, used without a copy when C-contiguous.)");
  c.def(py::init<>())
      .def_static(
          "load",
          [](py::handle path) {
            PyStack s;
            s.path = fspath(path);
            py::gil_scoped_release release;
            s.stack = std::make_shared<kernel::DeformationStack>(io::read_stack(s.path));
            return s;
          },
          py::arg("path"), "Reads a stack file; ffd.InvalidInput names the file, line and field when it is malformed.")
      .def_static(
          "from_json",
          [](const std::string& text, const std::string& name) {
            PyStack s;
            s.stack = std::make_shared<kernel::DeformationStack>(io::parse_stack(text, name));
            return s;
          },
          py::arg("text"), py::arg("name") = "<string>", "Parses stack JSON text; `name` stands for the file in messages.")
      .def(
          "save",
          [](PyStack& s, py::handle path) {
            const std::string p = fspath(path);
            {
              py::gil_scoped_release release;
              io::write_stack(*s.stack, p);
            }
            s.path = p;
          },
          py::arg("path"), "Writes the stack file atomically (round-trip decimals).")
      .def("to_json", [](const PyStack& s) { return io::stack_to_json(*s.stack); }, "The stack file's text.")
      .def_readonly("path", &PyStack::path, "The file it was loaded from or last saved to ('' when built in code).")
      .def_property(
          "units", [](const PyStack& s) { return s.stack->units(); },
          [](PyStack& s, const std::string& u) {
            auto copy = std::make_shared<kernel::DeformationStack>(*s.stack);
            copy->set_units(u);
            s.stack = std::move(copy);
          })
      .def("__len__", [](const PyStack& s) { return s.stack->size(); })
      .def_property_readonly(
          "types",
          [](const PyStack& s) {
            std::vector<std::string> t;
            for (std::size_t i = 0; i < s.stack->size(); ++i) t.emplace_back(s.stack->stage(i).type());
            return t;
          },
          "Each stage's type, in order: 'bernstein', 'twist', 'taper', 'bend', 'stretch', 'blend', 'skin'.")
      .def_property_readonly(
          "stages",
          [](const PyStack& s) {
            py::list out;
            for (std::size_t i = 0; i < s.stack->size(); ++i) out.append(to_python(stage_json(*s.stack, i)));
            return out;
          },
          "One dict per stage: index, type, name, global, and for a lattice origin, axes, degree, control_points.")
      .def("__repr__",
           [](const PyStack& s) {
             std::string t;
             for (std::size_t i = 0; i < s.stack->size(); ++i) t += (i ? ", " : "") + std::string(s.stack->stage(i).type());
             return "ffd.Stack([" + t + "]" + (s.path.empty() ? "" : ", path='" + s.path + "'") + ")";
           })
      // Building and editing lattices.
      .def(
          "add_lattice",
          [](PyStack& s, py::object lo, py::object hi, py::object degree, py::object origin, py::object axes,
             const std::string& name) {
            const kernel::Degree d = degree_arg(degree);
            kernel::Frame frame;
            if (!origin.is_none() || !axes.is_none()) {
              if (!lo.is_none() || !hi.is_none()) throw py::value_error("give the box as lo, hi or as origin, axes, not both");
              if (origin.is_none() || axes.is_none()) throw py::value_error("origin and axes go together");
              const PointsArg a = points_arg(axes, "add_lattice: axes (rows S, T, U)");
              if (a.n != 3) throw py::value_error("add_lattice: axes must be three rows S, T, U; got " + std::to_string(a.n));
              kernel::Mat3 M;
              for (int r = 0; r < 3; ++r)
                for (int col = 0; col < 3; ++col) M(col, r) = a.data[3 * r + col];  // the rows are the edge vectors
              frame = kernel::Frame(vec3_arg(origin, "add_lattice: origin"), M);
            } else {
              if (lo.is_none() || hi.is_none()) throw py::value_error("add_lattice needs lo and hi (or origin and axes)");
              const Vec3 l = vec3_arg(lo, "add_lattice: lo"), h = vec3_arg(hi, "add_lattice: hi");
              static const char* const kAxis[] = {"x", "y", "z"};
              for (int k = 0; k < 3; ++k)
                if (!(std::isfinite(l[k]) && std::isfinite(h[k]) && h[k] > l[k]))
                  throw py::value_error(std::string("add_lattice: hi.") + kAxis[k] + " (" + report::format_double(h[k]) +
                                        ") must be greater than lo." + kAxis[k] + " (" + report::format_double(l[k]) + ")");
              frame = kernel::Frame::axis_aligned(l, h);
            }
            auto copy = std::make_shared<kernel::DeformationStack>(*s.stack);
            copy->push_back(std::make_unique<kernel::BernsteinStage>(kernel::BernsteinLattice(frame, d), name));
            s.stack = std::move(copy);
            return s.stack->size() - 1;
          },
          py::arg("lo") = py::none(), py::arg("hi") = py::none(), py::arg("degree") = py::make_tuple(3, 3, 3),
          py::kw_only(), py::arg("origin") = py::none(), py::arg("axes") = py::none(), py::arg("name") = "",
          "Appends an undeformed Bernstein lattice on the box lo..hi (or the frame origin + rows of axes); returns its index.")
      .def(
          "control_points",
          [](const PyStack& s, py::object stage) {
            return points_array(lattice_of(s, lattice_stage(s, stage)).control_points());
          },
          py::arg("stage") = py::none(), "The lattice's control points, ((L+1)(M+1)(N+1), 3), k fastest.")
      .def(
          "rest_positions",
          [](const PyStack& s, py::object stage) {
            const kernel::BernsteinLattice& L = lattice_of(s, lattice_stage(s, stage));
            std::vector<Vec3> r;
            const kernel::Degree& d = L.degree();
            for (int i = 0; i <= d[0]; ++i)
              for (int j = 0; j <= d[1]; ++j)
                for (int k = 0; k <= d[2]; ++k) r.push_back(L.rest_position(i, j, k));
            return points_array(r);
          },
          py::arg("stage") = py::none(), "The undeformed control points (the identity), in the same order.")
      .def(
          "set_control_points",
          [](PyStack& s, py::handle points, py::object stage) {
            const std::size_t i = lattice_stage(s, stage);
            const kernel::BernsteinLattice& L = lattice_of(s, i);
            const PointsArg p = points_arg(points, "set_control_points: points");
            if (p.n != static_cast<std::size_t>(L.num_control_points()))
              throw py::value_error("set_control_points: points has " + std::to_string(p.n) + " rows; the lattice of degree (" +
                                    std::to_string(L.degree()[0]) + ", " + std::to_string(L.degree()[1]) + ", " +
                                    std::to_string(L.degree()[2]) + ") has " + std::to_string(L.num_control_points()));
            std::vector<Vec3> v(p.n);
            for (std::size_t q = 0; q < p.n; ++q) v[q] = Vec3(p.data[3 * q], p.data[3 * q + 1], p.data[3 * q + 2]);
            replace_lattice(s, i, kernel::BernsteinLattice(L.frame(), L.degree(), std::move(v)));
          },
          py::arg("points"), py::arg("stage") = py::none(), "Replaces every control point of the lattice (k fastest).")
      .def(
          "index", [](const PyStack& s, int i, int j, int k, py::object stage) {
            const kernel::BernsteinLattice& L = lattice_of(s, lattice_stage(s, stage));
            const kernel::Degree& d = L.degree();
            if (i < 0 || j < 0 || k < 0 || i > d[0] || j > d[1] || k > d[2])
              throw py::index_error("(" + std::to_string(i) + ", " + std::to_string(j) + ", " + std::to_string(k) +
                                    ") is outside the lattice of degree (" + std::to_string(d[0]) + ", " + std::to_string(d[1]) +
                                    ", " + std::to_string(d[2]) + ")");
            return L.index(i, j, k);
          },
          py::arg("i"), py::arg("j"), py::arg("k"), py::arg("stage") = py::none(), "The row of control point (i, j, k).")
      .def(
          "free_points",
          [](const PyStack& s, py::object stage, int rest_layers) {
            return kernel::free_control_points(lattice_of(s, lattice_stage(s, stage)), rest_layers).indices;
          },
          py::arg("stage") = py::none(), py::arg("rest_layers") = -1,
          "Indices of the control points an edit may move (`ffd lattice points`).")
      // The map.
      .def(
          "map",
          [](const PyStack& s, py::handle points, py::handle out) {
            const PointsArg p = points_arg(points, "map: points");
            py::array_t<double> o = out_arg(out, p.n, "map: out");
            double* od = o.mutable_data();
            const auto stack = s.stack;
            {
              py::gil_scoped_release release;
              stack->map(p.data, od, p.n);
            }
            return o;
          },
          py::arg("points"), py::arg("out") = py::none(),
          "F(points), (N, 3). `out` (an (N, 3) float64 C-contiguous array, may be `points`) receives the result.")
      .def(
          "inverse",
          [](const PyStack& s, py::handle points, py::handle out, bool return_status) -> py::object {
            const PointsArg p = points_arg(points, "inverse: points");
            py::array_t<double> o = out_arg(out, p.n, "inverse: out");
            if (!out.is_none() && o.data() == p.data) throw py::value_error("inverse: out must not be points");
            py::array_t<std::int8_t> status(static_cast<py::ssize_t>(p.n));
            double* od = o.mutable_data();
            std::int8_t* sd = status.mutable_data();
            const auto stack = s.stack;
            {
              py::gil_scoped_release release;
              std::vector<kernel::InverseStatus> st(p.n);
              stack->inverse(p.data, od, st.data(), p.n);
              for (std::size_t i = 0; i < p.n; ++i) {
                sd[i] = static_cast<std::int8_t>(st[i]);
                if (!kernel::converged(st[i]))
                  for (int c = 0; c < 3; ++c) od[3 * i + c] = std::numeric_limits<double>::quiet_NaN();
              }
            }
            if (return_status) return py::make_tuple(o, status);
            return std::move(o);
          },
          py::arg("points"), py::arg("out") = py::none(), py::arg("return_status") = false,
          "F^-1(points), (N, 3); rows without a preimage are NaN. With return_status, also an int8 status per point "
          "(ffd.INVERSE_STATUS names them).")
      .def(
          "jacobian",
          [](const PyStack& s, py::handle points) {
            const PointsArg p = points_arg(points, "jacobian: points");
            py::array_t<double> J({static_cast<py::ssize_t>(p.n), py::ssize_t(3), py::ssize_t(3)});
            double* jd = J.mutable_data();
            const auto stack = s.stack;
            {
              py::gil_scoped_release release;
              // Stage methods may be called from TBB workers concurrently (stage.hpp).
              tbb::parallel_for(tbb::blocked_range<std::size_t>(0, p.n, 1024), [&](const tbb::blocked_range<std::size_t>& r) {
                for (std::size_t i = r.begin(); i != r.end(); ++i) {
                  const kernel::Mat3 Ji = stack->jacobian(Vec3(p.data[3 * i], p.data[3 * i + 1], p.data[3 * i + 2]));
                  for (int a = 0; a < 3; ++a)
                    for (int b = 0; b < 3; ++b) jd[9 * i + 3 * a + b] = Ji(a, b);
                }
              });
            }
            return J;
          },
          py::arg("points"), "dF/dx at each point, (N, 3, 3): J[i, r, c] = dF_r/dx_c (chain rule through the stages).")
      .def("certify", &certify, py::arg("solid") = py::none(), py::arg("effort") = 1,
           "The certificate as `ffd check STACK [--solid SOLID] --json` prints it, as a dict.");

  m.attr("INVERSE_STATUS") = py::make_tuple("converged", "identity", "no_preimage", "failed");

  // The C++ batch timed in C++ on the same buffers: what benchmarks/python compares the Python call with.
  m.def(
      "_time_map",
      [](const PyStack& s, py::handle points, py::handle out, int repeats) {
        const PointsArg p = points_arg(points, "_time_map: points");
        py::array_t<double> o = out_arg(out, p.n, "_time_map: out");
        double* od = o.mutable_data();
        const auto stack = s.stack;
        double best = std::numeric_limits<double>::infinity();
        py::gil_scoped_release release;
        for (int r = 0; r < repeats; ++r) {
          const auto t0 = std::chrono::steady_clock::now();
          stack->map(p.data, od, p.n);
          best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
        }
        return best;
      },
      py::arg("stack"), py::arg("points"), py::arg("out"), py::arg("repeats") = 5);
}

}  // namespace ffd::python
