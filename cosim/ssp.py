"""SSP 1.0 System Structure Description (``.ssd``): write and read.

``write_ssd(system, path)`` turns a system into a standard ``.ssd``: one
``ssd:Component`` per FMU (``source`` relative to the ``.ssd``), its
connectors (the connected inputs and outputs, with their FMI types), inline
``ssd:ParameterBindings`` with an ``ssv:ParameterSet`` of the start values,
``ssd:Connections``, and ``ssd:DefaultExperiment``.  The macro step, the
algorithm and the multi-rate factors, which SSP 1.0 does not standardise,
go into an ``ssc:Annotation`` of type ``org.teleop-fmi.cosim`` that other
importers ignore, with the extra recorded outputs (``record``).  The files
validate against the SSP 1.0 schema (tested with the XSD shipped in fmpy)
and FMPy's own SSP importer runs them (it ignores inline parameter
bindings).  ``read_ssd`` reads such files back (and any SSP 1.0
file using the same subset: FMU components, inline real parameters,
connections).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from pathlib import Path

from .files import atomic_write, extract_zip, zip_problem
from .system import System, SystemError_, parse_system, read_text

SSD = "http://ssp-standard.org/SSP1/SystemStructureDescription"
SSC = "http://ssp-standard.org/SSP1/SystemStructureCommon"
SSV = "http://ssp-standard.org/SSP1/SystemStructureParameterValues"
ANNOTATION = "org.teleop-fmi.cosim"
ET.register_namespace("ssd", SSD)
ET.register_namespace("ssc", SSC)
ET.register_namespace("ssv", SSV)


def _q(ns: str, tag: str) -> str:
    return f"{{{ns}}}{tag}"


def write_ssd(system: System, path: str | Path) -> Path:
    """Write ``system`` as an SSP 1.0 ``.ssd`` at ``path`` (FMU paths made relative to it)."""
    import os

    path = Path(path)
    where = path.parent.resolve()
    root = _ssd_tree(system, {n: os.path.relpath(c.fmu, where) for n, c in system.components.items()})
    atomic_write(path, lambda tmp: ET.ElementTree(root).write(tmp, encoding="UTF-8", xml_declaration=True))
    return path


def _ssd_tree(system: System, sources: dict[str, str]) -> ET.Element:
    """The ``ssd:SystemStructureDescription`` of ``system``, component ``n`` referring to ``sources[n]``."""
    head = {"version": "1.0", "name": system.name}
    if system.description:
        head["description"] = system.description  # ssc:ABaseElement: a human-readable description
    root = ET.Element(_q(SSD, "SystemStructureDescription"), head)
    sys_el = ET.SubElement(root, _q(SSD, "System"), {"name": system.name})
    elements = ET.SubElement(sys_el, _q(SSD, "Elements"))
    for comp in system.components.values():
        el = ET.SubElement(
            elements,
            _q(SSD, "Component"),
            {"name": comp.name, "type": "application/x-fmu-sharedlibrary", "source": sources[comp.name]},
        )
        connectors = ET.SubElement(el, _q(SSD, "Connectors"))
        names = [(c.src_var, "output") for c in system.connections if c.src == comp.name]
        names += [(c.dst_var, "input") for c in system.connections if c.dst == comp.name]
        seen = set()
        for name, kind in names:
            if (name, kind) in seen:
                continue
            seen.add((name, kind))
            conn = ET.SubElement(connectors, _q(SSD, "Connector"), {"name": name, "kind": kind})
            ET.SubElement(conn, _q(SSC, "Real"))
        if comp.parameters:
            bindings = ET.SubElement(el, _q(SSD, "ParameterBindings"))
            binding = ET.SubElement(bindings, _q(SSD, "ParameterBinding"))
            values = ET.SubElement(binding, _q(SSD, "ParameterValues"))
            pset = ET.SubElement(values, _q(SSV, "ParameterSet"), {"version": "1.0", "name": f"{comp.name}_start"})
            params = ET.SubElement(pset, _q(SSV, "Parameters"))
            for pname, value in comp.parameters.items():
                p = ET.SubElement(params, _q(SSV, "Parameter"), {"name": pname})
                ET.SubElement(p, _q(SSV, "Real"), {"value": repr(float(value))})
    conns = ET.SubElement(sys_el, _q(SSD, "Connections"))
    for c in system.connections:
        ET.SubElement(
            conns,
            _q(SSD, "Connection"),
            {"startElement": c.src, "startConnector": c.src_var, "endElement": c.dst, "endConnector": c.dst_var},
        )
    ET.SubElement(root, _q(SSD, "DefaultExperiment"), {"startTime": "0", "stopTime": repr(system.stop_time)})
    annotations = ET.SubElement(root, _q(SSD, "Annotations"))
    ann = ET.SubElement(annotations, _q(SSC, "Annotation"), {"type": ANNOTATION})
    ET.SubElement(
        ann,
        "Cosimulation",
        {
            "stepSize": repr(system.step),
            "algorithm": system.algorithm,
            "loopTolerance": repr(system.loop_tolerance),
            "loopIterations": str(system.loop_iterations),
            "loopSolver": system.loop_solver,
            "every": " ".join(f"{c.name}:{c.every}" for c in system.components.values() if c.every != 1),
            "record": " ".join(system.record),
        },
    )
    ET.indent(root)
    return root


def write_ssp(system: System, path: str | Path) -> Path:
    """Write ``system`` as a self-contained SSP 1.0 package (``.ssp``, a zip): ``SystemStructure.ssd`` with the
    components' FMUs under ``resources/`` (one copy per FMU file, referred to as ``resources/<name>.fmu``).
    Deterministic bytes (fixed entry order, time stamps and permissions); written to a temporary file, then
    renamed."""
    import zipfile

    path = Path(path)
    names: dict[Path, str] = {}
    for comp in system.components.values():
        if comp.fmu not in names:
            stem, k = comp.fmu.stem, 1
            name = f"{stem}.fmu"
            while name in names.values():  # two different files with one name
                k += 1
                name = f"{stem}_{k}.fmu"
            names[comp.fmu] = name
    root = _ssd_tree(system, {n: f"resources/{names[c.fmu]}" for n, c in system.components.items()})
    ssd = ET.tostring(root, encoding="UTF-8", xml_declaration=True)
    entries = [("SystemStructure.ssd", ssd), *sorted((f"resources/{n}", f.read_bytes()) for f, n in names.items())]

    def write(tmp: str) -> None:
        with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as zf:
            for name, data in entries:
                info = zipfile.ZipInfo(name, date_time=(1980, 1, 1, 0, 0, 0))
                info.external_attr = 0o644 << 16
                info.compress_type = zipfile.ZIP_DEFLATED
                zf.writestr(info, data)

    atomic_write(path, write)
    return path


MAX_SSP_BYTES = 1 << 30  # unpacked size limit of an .ssp


def read_ssp(path: str | Path) -> System:
    """Read an SSP 1.0 package: check its entries (:func:`cosim.files.zip_problem`: relative names, no
    encryption, stored/deflated, at most :data:`MAX_SSP_BYTES` unpacked; the same for the FMUs inside it),
    unpack it into a temporary folder (removed when the process ends, at once on an error), checking every
    entry's size and CRC, and read its ``SystemStructure.ssd``, whose components must refer to FMUs inside it."""
    import atexit
    import shutil
    import tempfile
    import zipfile

    path = Path(path)
    source = str(path)
    if not path.is_file():
        raise SystemError_(source, "<file>", "an existing .ssp file")
    try:
        zf = zipfile.ZipFile(path)
    except (zipfile.BadZipFile, OSError, ValueError, EOFError) as exc:
        raise SystemError_(source, "<zip>", "an SSP package (a zip archive)", str(exc)) from None
    with zf:
        problem = zip_problem(zf, MAX_SSP_BYTES)
        if problem:
            raise SystemError_(source, *problem)
        if "SystemStructure.ssd" not in zf.namelist():
            raise SystemError_(source, "SystemStructure.ssd", "the package's system structure description")
        folder = Path(tempfile.mkdtemp(prefix="cosim-ssp-"))
        try:
            try:
                extract_zip(zf, folder)
            except (zipfile.BadZipFile, OSError) as exc:
                raise SystemError_(source, "<zip>", "an intact archive", str(exc)) from None
            for info in zf.infolist():
                if info.filename.lower().endswith(".fmu") and not info.is_dir():
                    _check_packed_fmu(folder / info.filename, f"{source}!{info.filename}")
            system = read_ssd(folder / "SystemStructure.ssd", f"{source}!SystemStructure.ssd", package=folder)
        except BaseException:
            shutil.rmtree(folder, ignore_errors=True)
            raise
    atexit.register(shutil.rmtree, folder, True)
    return system


def _check_packed_fmu(fmu: Path, source: str) -> None:
    """An FMU inside a package: a zip archive whose entries pass :func:`cosim.files.zip_problem`."""
    import zipfile

    try:
        with zipfile.ZipFile(fmu) as zf:
            problem = zip_problem(zf, MAX_SSP_BYTES)
    except (zipfile.BadZipFile, OSError, ValueError, EOFError) as exc:
        raise SystemError_(source, "<zip>", "an FMU (a zip archive)", str(exc)) from None
    if problem:
        raise SystemError_(source, *problem)


def read_ssd(path: str | Path, source: str | None = None, package: Path | None = None) -> System:
    """Read an SSP 1.0 ``.ssd`` (the subset written by :func:`write_ssd`); ``source`` names it in errors.  With
    ``package`` (the unpacked ``.ssp``), every component's source must be a relative path inside it."""
    path = Path(path)
    source = source or str(path)
    text = read_text(path, source, "SSD file")
    if "<!DOCTYPE" in text or "<!ENTITY" in text:
        raise SystemError_(source, "<xml>", "no DOCTYPE/ENTITY declarations")
    try:
        root = ET.fromstring(text)
    except ET.ParseError as exc:
        raise SystemError_(source, "<xml>", "well-formed XML", str(exc)) from None
    if root.tag != _q(SSD, "SystemStructureDescription"):
        raise SystemError_(source, "<root>", "an ssd:SystemStructureDescription", root.tag)
    sys_el = root.find(_q(SSD, "System"))
    if sys_el is None:
        raise SystemError_(source, "System", "an ssd:System element")
    name = root.get("name") or sys_el.get("name") or path.stem
    settings = {
        "stepSize": None,
        "algorithm": "gauss-seidel",
        "loopTolerance": "1e-10",
        "loopIterations": "0",
        "loopSolver": "newton",
        "every": "",
        "record": "",
    }
    for ann in root.iter(_q(SSC, "Annotation")):
        if ann.get("type") == ANNOTATION:
            co = ann.find("Cosimulation")
            if co is not None:
                settings.update({k: v for k, v in co.attrib.items() if k in settings})
    every: dict[str, object] = {}
    for item in settings["every"].split():
        cname, _, k = item.partition(":")
        if cname in every:
            raise SystemError_(source, "Annotation every", "each component once", f"{cname!r} twice")
        every[cname] = _number(k, int)
    # the same document as the compact YAML form, validated by the same code (names, numbers, connections)
    doc: dict[str, object] = {"name": name, "description": root.get("description", "")}
    components: dict[str, dict] = {}
    for el in sys_el.iter(_q(SSD, "Component")):
        cname = el.get("name", "")
        src = el.get("source")
        if not src:
            raise SystemError_(source, f"Component {cname}", "a 'source' FMU")
        if cname in components:
            raise SystemError_(source, f"Component {cname}", "unique component names", "a duplicate")
        if package is not None:
            inside = (path.parent / src).resolve()
            if (
                "\\" in src
                or ":" in src
                or src.startswith("/")
                or ".." in src.split("/")
                or not inside.is_relative_to(package.resolve())
            ):
                raise SystemError_(source, f"Component {cname} source", "a relative path inside the package", repr(src))
        params: dict[str, object] = {}
        for p in el.iter(_q(SSV, "Parameter")):
            real = p.find(_q(SSV, "Real"))
            if real is None or real.get("value") is None:
                raise SystemError_(source, f"Component {cname} parameter {p.get('name')}", "an ssv:Real value")
            if p.get("name", "") in params:
                raise SystemError_(source, f"Component {cname} parameter {p.get('name')}", "unique parameter names")
            params[p.get("name", "")] = _number(real.get("value"), float)
        components[cname] = {"fmu": src, "parameters": params, "every": every.pop(cname, 1)}
    if every:
        raise SystemError_(source, "Annotation every", "declared components", ", ".join(every))
    doc["components"] = components
    doc["connections"] = [
        [
            f"{c.get('startElement', '')}.{c.get('startConnector', '')}",
            f"{c.get('endElement', '')}.{c.get('endConnector', '')}",
        ]
        for c in sys_el.iter(_q(SSD, "Connection"))
    ]
    exp = root.find(_q(SSD, "DefaultExperiment"))
    if settings["stepSize"] is None or exp is None or exp.get("stopTime") is None:
        raise SystemError_(source, "DefaultExperiment/Annotation", "a stop time and an org.teleop-fmi.cosim stepSize")
    if _number(exp.get("startTime", "0"), float) != 0.0:
        raise SystemError_(source, "DefaultExperiment.startTime", "0 (runs start at t = 0)", repr(exp.get("startTime")))
    doc["step"] = _number(settings["stepSize"], float)
    doc["stop_time"] = _number(exp.get("stopTime"), float)
    doc["algorithm"] = settings["algorithm"]
    doc["loop_tolerance"] = _number(settings["loopTolerance"], float)
    doc["loop_iterations"] = _number(settings["loopIterations"], int)
    doc["loop_solver"] = settings["loopSolver"]
    doc["record"] = settings["record"].split()
    return parse_system(doc, source, path.parent)


def _number(text: str | None, kind: type) -> object:
    """``text`` as an int/float, or the text itself (which the validators then reject with its value)."""
    try:
        return kind(text)
    except (TypeError, ValueError):
        return text
