"""One vocabulary: every public signature, walked.

- one name per idea: ``initial_state`` (not ``initial``), ``method`` (not ``solver``),
  ``steps_per_period``, ``transient``, ``periods``, ``nu`` for the period of an orbit in
  mesh periods (not ``subharmonic``);
- speeds in rad/s; a parameter that takes rpm says so in its name (``_rpm``);
- options keyword-only: after the first two positional parameters, a parameter with a
  default is keyword-only (old positional calls are accepted for one release with a
  DeprecationWarning, see :mod:`gearmbs.deprecation`).
"""

import importlib
import inspect
import pkgutil
import re

import gearmbs

RENAMED = {"initial": "initial_state", "solver": "method", "subharmonic": "nu",
           "steps": "steps_per_period", "n_periods": "periods", "rpm": "<speed>_rpm",
           "transient_periods": "transient"}  # fmt: skip
# signatures that keep a documented positional form, with the reason
POSITIONAL_EXCEPTIONS = {
    # the sampled trajectory is the data, not options: energy_balance(params, tau, u, du)
    "gearmbs.analysis.energy.energy_balance",
    # the sweep's range is its one required quantity: frequency_response_hb(p, "Omega", a, b)
    "gearmbs.periodic.oscillator.frequency_response_hb",
}
# formulas: their arguments are the symbols of the equation they evaluate (often in inner
# loops, where a wrapper would cost), so they stay positional: the Fourier series, the mesh
# force, the beam element, line-of-action vectors, tooth compliances, internal solver steps
FORMULAS = (
    "gearmbs.pair.excitation.", "gearmbs.pair.mesh.", "gearmbs.gearbox.beam.",
    "gearmbs.gearbox.helical.line_of_action", "gearmbs.gearbox.helical.mesh_vector",
    "gearmbs.gearbox.helical.slice_vectors", "gearmbs.geometry.spur.fillet_foundation_compliance",
    "gearmbs.geometry.spur.pair_rim_factor", "gearmbs.geometry.spur.tooth_compliance",
    "gearmbs.geometry.spur.GearPairGeometry.pair_compliance", "gearmbs.errors.",
    "gearmbs.periodic.gearbox.GearboxHB.residual", "gearmbs.periodic.oscillator.contact_events",
    "gearmbs.periodic.oscillator.event_monodromy", "gearmbs.periodic.oscillator.continuation",
    "gearmbs.periodic.oscillator.leave_period_doubling",
    "gearmbs.periodic.oscillator.converged_multipliers",
    "gearmbs.gearbox.assembly.modes_from_matrices", "gearmbs.gearbox.assembly.state_space_modes",
    "gearmbs.gearbox.assembly.mode_kinds", "gearmbs.planetary.lumped.mode_kinds",
    "gearmbs.stage_cli.", "gearmbs.reproduce.fig5", "gearmbs.reproduce.fig6",
    "gearmbs.crosscheck.", "gearmbs.gearbox.description.disc_inertia",
    "gearmbs.geometry.load_distribution.lead_gap",
    # file writers read as (path, data, comment)
    "gearmbs.io.",
)


def _public_modules():
    names = ["gearmbs"]
    for info in pkgutil.walk_packages(gearmbs.__path__, "gearmbs."):
        leaf = info.name.rpartition(".")[2]
        if leaf.startswith("_") or leaf in ("kernel", "cli", "__main__"):
            continue
        names.append(info.name)
    for name in names:
        yield name, importlib.import_module(name)


def _callables():
    seen = set()
    for modname, mod in _public_modules():
        for name, obj in vars(mod).items():
            if name.startswith("_") or getattr(obj, "__module__", None) != modname:
                continue
            if inspect.isfunction(obj):
                key = f"{modname}.{name}"
                if key not in seen:
                    seen.add(key)
                    yield key, obj
            elif inspect.isclass(obj):
                for mname, meth in vars(obj).items():
                    if mname.startswith("_"):
                        continue
                    func = meth.__func__ if isinstance(meth, (classmethod, staticmethod)) else meth
                    if inspect.isfunction(func):
                        key = f"{modname}.{name}.{mname}"
                        if key not in seen:
                            seen.add(key)
                            yield key, func


def test_the_walk_sees_the_package():
    keys = [k for k, _ in _callables()]
    assert len(keys) > 150
    assert "gearmbs.pair.sdof.simulate" in keys and "gearmbs.analysis.classify.classify" in keys


def test_one_name_per_idea():
    bad = []
    for key, func in _callables():
        for p in inspect.signature(func).parameters:
            if p in RENAMED:
                bad.append(f"{key}({p}=...): use {RENAMED[p]}")
    assert not bad, "\n".join(bad)


def test_rpm_only_where_the_name_says_so():
    bad = []
    for key, func in _callables():
        doc = inspect.getdoc(func) or ""
        for p in inspect.signature(func).parameters:
            if p.endswith("_rpm"):
                continue
            # the numpydoc entry of this parameter: "p : type\n    description"
            m = re.search(rf"^\s*{re.escape(p)}\b[^\n]*:[^\n]*\n((?:[ \t]+[^\n]*\n?)*)", doc, re.M)
            text = m.group(0) if m else ""
            if "speed" in p and re.search(r"\brpm\b|revolutions per minute", text):
                bad.append(f"{key}: {p} is documented in rpm; call it {p}_rpm (rad/s otherwise)")
    assert not bad, "\n".join(bad)


def test_options_are_keyword_only():
    bad = []
    for key, func in _callables():
        if key in POSITIONAL_EXCEPTIONS or key.startswith(FORMULAS):
            continue
        params = list(inspect.signature(func).parameters.values())
        if params and params[0].name in ("self", "cls"):
            params = params[1:]
        for i, p in enumerate(params):
            if (i >= 2 and p.kind == p.POSITIONAL_OR_KEYWORD
                    and p.default is not inspect.Parameter.empty):  # fmt: skip
                bad.append(f"{key}: `{p.name}` (parameter {i + 1}) should be keyword-only")
                break
    assert not bad, f"{len(bad)} signatures:\n" + "\n".join(bad)
