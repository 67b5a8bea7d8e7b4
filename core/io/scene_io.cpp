// Scene files: parsing and validation.
// SPDX-License-Identifier: MIT
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <vector>

#include "core/error.hpp"
#include "core/io/contact_law_io.hpp"
#include "core/io/json_fields.hpp"
#include "core/io/scene.hpp"
#include "core/packing/generator.hpp"

namespace dem {
namespace {

PackingSpec read_packing_spec(JsonFields& f) {
  PackingSpec spec;
  spec.particles = static_cast<std::size_t>(
      f.integer("particles", 1, static_cast<std::int64_t>(ranges::kMaxParticles)));
  spec.mean_radius = f.number_or("mean_radius", spec.mean_radius, 1e-300, 1e300);
  spec.radius_ratio = f.number_or("radius_ratio", spec.radius_ratio, 1.0, 10.0);
  spec.packing_fraction =
      f.number_or("packing_fraction", spec.packing_fraction, 1e-6, kMaxPackingFraction);
  spec.seed = static_cast<std::uint64_t>(f.integer_or("seed", 1, 0, INT64_MAX));
  return spec;
}

// packing.format, packing.cell and packing.scale: how to read a foreign packing file.
PackingReadOptions read_packing_read_options(JsonFields& f) {
  PackingReadOptions o;
  if (f.has("format")) o.format = packing_file_format(f.text("format"), f.path("format"));
  if (f.has("cell")) {
    const nlohmann::json& cell = f.member("cell");
    const std::string where = f.path("cell");
    std::vector<double> numbers;
    const auto take = [&](const nlohmann::json& v) {
      if (!v.is_number()) {
        throw InputError(where +
                         " must hold numbers: [a, b, c] (box edges) or [[ax, ay, az], "
                         "[bx, by, bz], [cx, cy, cz]] (edge vectors), in the file's unit");
      }
      numbers.push_back(v.get<double>());
    };
    if (cell.is_array() && cell.size() == 3 && cell[0].is_array()) {
      for (const nlohmann::json& edge : cell) {
        if (!edge.is_array() || edge.size() != 3) take(nullptr);
        for (const nlohmann::json& v : edge) take(v);
      }
    } else if (cell.is_array() && cell.size() == 3) {
      for (const nlohmann::json& v : cell) take(v);
    } else {
      take(nullptr);
    }
    o.cell = cell_from_numbers(numbers, where);
  }
  o.scale = f.number_or("scale", 1.0, 1e-300, 1e300);
  return o;
}

// The explicit path's keys of "solver" (types "explicit" and "auto").
ExplicitOptions read_explicit_solver(JsonFields& f) {
  ExplicitOptions o;
  o.tests = explicit_tests_from_string(f.text_or("tests", to_string(o.tests)), f.path("tests"));
  o.strain = f.number_or("strain", o.strain, 1e-12, 0.1);
  o.ramp_steps = static_cast<int>(f.integer_or("ramp_steps", o.ramp_steps, 1, 100000000));
  o.damping.local = f.number_or("local_damping", o.damping.local, 0.0, 0.999);
  o.damping.viscous = f.number_or("viscous_damping", o.damping.viscous, 0.0, 1.0);
  o.density_scaling = f.flag_or("density_scaling", o.density_scaling);
  o.density = f.number_or("density", o.density, 1e-300, 1e300);
  o.time_step = f.number_or("time_step", o.time_step, 0.0, 1e300);
  o.time_step_safety = f.number_or("time_step_safety", o.time_step_safety, 1e-6, 1.0);
  const std::string policy = f.text_or("time_step_policy", "reduce");
  if (policy != "reduce" && policy != "refuse") {
    throw InputError(f.path("time_step_policy") + " must be \"reduce\" or \"refuse\", got \"" +
                     policy + "\"");
  }
  o.refuse_unstable_time_step = policy == "refuse";
  o.servo_gain = f.number_or("servo_gain", o.servo_gain, 1e-9, 1.0);
  o.lateral_stress = f.number_or("lateral_stress", o.lateral_stress, -1e300, 1e300);
  o.stress_tolerance = f.number_or("stress_tolerance", o.stress_tolerance, 1e-14, 1.0);
  o.settle_tolerance = f.number_or("settle_tolerance", o.settle_tolerance, 1e-14, 1.0);
  o.settle_window = static_cast<int>(f.integer_or("settle_window", o.settle_window, 2, 1000000));
  o.force_ratio_tolerance = f.number_or("force_ratio_tolerance", o.force_ratio_tolerance, 0.0, 1.0);
  o.measure_interval =
      static_cast<int>(f.integer_or("measure_interval", o.measure_interval, 1, 1000000));
  o.max_steps = static_cast<long>(f.integer_or("max_steps", o.max_steps, 1, 1000000000));
  if (f.has("contacts")) {
    JsonFields c(f.member("contacts"), f.path("contacts"));
    o.contacts.enabled = c.flag_or("enabled", true);
    o.contacts.modulus = c.number_or("modulus", o.contacts.modulus, 0.0, 1e300);
    o.contacts.stiffness_ratio =
        c.number_or("stiffness_ratio", o.contacts.stiffness_ratio, 0.0, 1e300);
    o.contacts.friction = c.number_or("friction", o.contacts.friction, 0.0, 1e6);
    o.contacts.skin = c.number_or("skin", o.contacts.skin, 1e-6, 10.0);
    c.finish();
  }
  std::string where = f.path("");
  where.pop_back();  // "<scene>: solver." -> "<scene>: solver"
  validate(o, where);
  return o;
}

StaticSolverOptions read_solver(JsonFields& f, SolverType& type, ExplicitOptions& explicit_solver) {
  StaticSolverOptions s;
  type = solver_type_from_string(f.text_or("type", to_string(type)), f.path("type"));
  if (type != SolverType::static_equilibrium) explicit_solver = read_explicit_solver(f);
  if (type == SolverType::explicit_dem) return s;  // the static keys are then unknown keys
  s.tolerance = f.number_or("tolerance", s.tolerance, ranges::kSolverTolerance);
  s.max_iterations =
      static_cast<int>(f.integer_or("max_iterations", s.max_iterations, 1, 10000000));
  const std::string cases = f.text_or("load_cases", "all");
  if (cases == "all") {
    s.cases = LoadCases::all;
  } else if (cases == "normal") {
    s.cases = LoadCases::normal;
  } else {
    throw InputError(f.path("load_cases") + " must be \"all\" or \"normal\", got \"" + cases +
                     "\"");
  }
  return s;
}

// The "bonding" keys: the gap, and the one home of the RVE's interface and pore rules.
void read_bonding(JsonFields& f, Scene& scene, RveRules& rules) {
  scene.is_gap_ratio_given = f.has("gap_ratio");
  scene.bonding.gap_ratio = f.number_or("gap_ratio", scene.bonding.gap_ratio, ranges::kGapRatio);
  rules.interface = interface_rule_from_string(
      f.text_or("interface_rule", to_string(rules.interface)), f.path("interface_rule"));
  rules.pore =
      pore_rule_from_string(f.text_or("pore_rule", to_string(rules.pore)), f.path("pore_rule"));
}

RveScene read_inclusions(JsonFields& f) {
  RveScene rve;
  InclusionSpec& spec = rve.spec;
  spec.layout = inclusion_layout_from_string(f.text_or("layout", "fcc"), f.path("layout"));
  spec.kind = inclusion_kind_from_string(f.text_or("kind", "solid"), f.path("kind"));
  spec.fraction = f.number("fraction", 0.0, close_packing_fraction(spec.layout));
  spec.cells = static_cast<int>(f.integer_or("cells", 1, 1, 64));
  spec.count = static_cast<std::size_t>(f.integer_or("count", 8, 1, 100000));
  spec.seed = static_cast<std::uint64_t>(f.integer_or("seed", 1, 0, INT64_MAX));
  spec.min_gap = f.number_or("min_gap", spec.min_gap, 0.0, 1.0);
  if (f.has("offset")) {
    const nlohmann::json& o = f.member("offset");
    const auto in_range = [](const nlohmann::json& v) {
      return v.is_number() && v.get<double>() >= -1.0 && v.get<double>() <= 1.0;
    };
    if (!o.is_array() || o.size() != 3 || !in_range(o[0]) || !in_range(o[1]) || !in_range(o[2])) {
      throw InputError(f.path("offset") +
                       " must be three numbers in [-1, 1] (fractions of the cell edges), got " +
                       (o.is_array() && o.size() == 3
                            ? shown(o[0]) + ", " + shown(o[1]) + ", " + shown(o[2])
                            : shown(o)));
    }
    spec.offset = Eigen::Vector3d(o[0].get<double>(), o[1].get<double>(), o[2].get<double>());
  }
  if (spec.kind == InclusionKind::solid) rve.material = f.text("material");
  return rve;
}

}  // namespace

Scene parse_scene(const std::string& text, const std::string& source, const std::string& base_dir) {
  const nlohmann::json doc = parse_json_text(text, source);
  Scene scene;
  scene.source = source;
  scene.bonding.gap_ratio_name = "bonding.gap_ratio";
  JsonFields top(doc, source);
  top.expect("format", "dempc-scene");
  const std::int64_t version = top.integer("version", 1, 1);
  (void)version;
  top.expect("units", "SI");

  JsonFields packing(top.member("packing"), top.path("packing"));
  if (packing.has("file")) {
    const std::filesystem::path file = packing.text("file");
    if (file.empty()) {
      throw InputError(packing.path("file") + " is empty: give the path of a packing file");
    }
    scene.packing_file = file.is_absolute() ? file.string() : (base_dir / file).string();
    scene.packing_read = read_packing_read_options(packing);
  } else {
    scene.generate = read_packing_spec(packing);
  }
  packing.finish();

  RveRules rules;
  if (top.has("bonding")) {
    JsonFields bonding(top.member("bonding"), top.path("bonding"));
    read_bonding(bonding, scene, rules);
    bonding.finish();
  }
  if (top.has("inclusions")) {
    JsonFields inclusions(top.member("inclusions"), top.path("inclusions"));
    scene.rve = read_inclusions(inclusions);
    inclusions.finish();
    scene.rve->rules = rules;
  }
  if (top.has("reference")) {
    JsonFields reference(top.member("reference"), top.path("reference"));
    const std::filesystem::path file = reference.text("file");
    scene.reference = SceneReference{
        file.is_absolute() ? file.string() : (base_dir / file).string(), reference.text("case")};
    reference.finish();
  }

  if (top.has("law")) {
    scene.bonding.law = read_contact_law(top.member("law"), top.path("law"));
    if (scene.rve && scene.bonding.law.name != ContactLawName::flat_joint) {
      throw InputError(top.path("law") + ".name = \"" + to_string(scene.bonding.law.name) +
                       "\" cannot be used with \"inclusions\": the RVE builder installs "
                       "flat-joint bonds only (use \"flat_joint\" or drop the inclusions)");
    }
  }
  JsonFields materials(top.member("materials"), top.path("materials"));
  for (const auto& item : top.member("materials").items()) {
    JsonFields m(materials.member(item.key()), materials.path(item.key()));
    if (m.has("calibration")) {
      // Local parameters and target moduli come from a calibration table, resolved by the apps;
      // until then the material is unusable (NaN E*), never silently a default.
      const std::filesystem::path file = m.text("calibration");
      scene.calibrations[item.key()] =
          CalibrationReference{file.is_absolute() ? file.string() : (base_dir / file).string(),
                               m.text_or("phase", item.key())};
      BondMaterial unresolved;
      unresolved.E_star = std::nan("");
      scene.materials[item.key()] = unresolved;
      m.finish();
      continue;
    }
    scene.materials[item.key()] = read_law_material(m, scene.bonding.law);
    if (m.has("E") || m.has("nu")) {
      const double E = m.number("E", ranges::kYoungModulus);
      const double nu = m.number("nu", ranges::kPoissonRatio);
      scene.moduli[item.key()] =
          from_bulk_shear(E / (3.0 * (1.0 - 2.0 * nu)), E / (2.0 * (1.0 + nu)));
    }
    m.finish();
    validate(scene.materials[item.key()], materials.path(item.key()));
  }
  materials.finish();
  if (scene.materials.empty()) throw InputError(top.path("materials") + " names no material");

  scene.matrix = top.text("matrix");
  if (!scene.materials.count(scene.matrix)) {
    throw InputError(top.path("matrix") + " = \"" + scene.matrix +
                     "\" is not one of the materials of the scene");
  }
  if (scene.rve && scene.rve->spec.kind == InclusionKind::solid) {
    if (!scene.materials.count(scene.rve->material)) {
      throw InputError(top.path("inclusions.material") + " = \"" + scene.rve->material +
                       "\" is not one of the materials of the scene");
    }
    if (scene.rve->material == scene.matrix) {
      throw InputError(top.path("inclusions.material") + " must differ from the matrix");
    }
  }
  if (top.has("solver")) {
    JsonFields solver(top.member("solver"), top.path("solver"));
    scene.solver = read_solver(solver, scene.solver_type, scene.explicit_solver);
    solver.finish();
  }
  // The explicit engine moves spheres with the mid-gap kinematics only.
  if (scene.bonding.law.name == ContactLawName::yade_cohfrict &&
      scene.bonding.law.avoid_granular_ratcheting &&
      scene.solver_type != SolverType::static_equilibrium) {
    throw InputError(top.path("law") +
                     ".avoidGranularRatcheting = true is modelled by the static solver only "
                     "(its non-symmetric kinematics, README \"Contact laws\"); use solver.type "
                     "\"static\", or avoidGranularRatcheting false");
  }
  // Unbonded contacts default to the matrix's E* and K*, which mean something else under
  // another law: there they must be given.
  const ContactOptions& contacts = scene.explicit_solver.contacts;
  if (scene.bonding.law.name != ContactLawName::flat_joint && contacts.enabled &&
      (contacts.modulus == 0.0 || contacts.stiffness_ratio == 0.0)) {
    throw InputError(top.path("solver.contacts") +
                     ": give \"modulus\" and \"stiffness_ratio\" under law " +
                     to_string(scene.bonding.law.name) +
                     " (their defaults are the flat joint's E* and K*)");
  }
  top.finish();
  return scene;
}

Scene load_scene(const std::string& path) {
  return parse_scene(read_text_file(path), path,
                     std::filesystem::path(path).parent_path().string());
}

}  // namespace dem
