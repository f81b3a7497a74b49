"""SSP 1.0 packages (System Structure and Parameterization, ``.ssp``).

:func:`write` packs the FMU with a parameter set for SSP tools (libcosim,
fmpy.ssp, OMSimulator, ...): a zip holding

* ``SystemStructure.ssd``: a system with one component, the FMU, with a
  connector for every variable the FMU exposes (input, outputs, parameters,
  calculated parameters; types as the model description gives them, units
  left to the FMU as SSP allows), the parameter set bound to the component,
  and the system's own connectors (the input ``a_floor`` and every output),
  connected to the component's, so that a tool can drive and read the system
  (fmpy.ssp drives only system connectors); a default experiment with the
  fixed step size in the Open Simulation Platform's annotation (read by
  libcosim; other tools ignore it);
* ``libcosim.ssd``: the same without the system's connectors, a variant SSD
  (SSP 1.0 allows several in a package) for libcosim, which connects
  components only and refuses a connection to the system: load it with
  ``CosimExecution.from_ssp_file("<unpacked package>/libcosim.ssd")`` and
  drive ``seat.a_floor`` with an override manipulator;
* ``resources/SeatSuspension.fmu``;
* ``resources/<name>.ssv``: the parameter set (:mod:`seatfmu.fmu.ssv`),
  every parameter of the FMU as ``ssv:Real`` or ``ssv:Integer``.

The names in the parameter set are the FMU's variable names: the binding
has no prefix (SSP 1.0, ParameterBinding), so they apply to the component.

With a ``controller`` (seatfmu.fmu.closed_loop.Controller) the system holds a
second component, ``controller`` (its FMU in ``resources/``, its parameters
in ``resources/controller.ssv``), connected to the seat by name as the
harness connects them: every controller input from the seat output of that
name, every seat command input from the controller output of that name. Both
SSDs carry these connections (libcosim takes connections between
components); the floor input stays the system's (SystemStructure.ssd) or an
override of ``seat.a_floor`` (libcosim.ssd), as without a controller.

With a ``floor`` (sine components), the floor input is a third component,
``floor`` (SeatFloor.fmu, a sum of up to four sines, its parameters in
``resources/floor.ssv``), connected to ``seat.a_floor`` in both SSDs: every
master then feeds the seat the same input, the floor's value at each
communication point held over the step, and the system has no input connector.
"""

from __future__ import annotations

import tempfile
import zipfile
from pathlib import Path

from lxml import etree

from .. import results
from ..errors import UsageError
from . import ssv
from .parameters import model_description, resolve

SSD = "http://ssp-standard.org/SSP1/SystemStructureDescription"
SSC = ssv.SSC
OSP = "http://opensimulationplatform.com/SSP/OSPAnnotations"  # libcosim's SSP annotations
COMPONENT = "seat"
CONTROLLER = "controller"
FLOOR = "floor"
FLOOR_COMPONENTS = 4  # SeatFloor.fmu's sines
SYSTEM = "SeatSystem"
INPUT = "a_floor"
_TYPES = {"Real": "Real", "Integer": "Integer", "Enumeration": "Integer", "Boolean": "Boolean"}
_KINDS = ("input", "output", "parameter", "calculatedParameter")


class SSPError(UsageError, ValueError):
    """A package that cannot be written; the message names the file (and the value)."""


def _connector(parent, name: str, kind: str, type_name: str):
    c = etree.SubElement(parent, f"{{{SSD}}}Connector", name=name, kind=kind)
    etree.SubElement(c, f"{{{SSC}}}{type_name}")
    return c


LIBCOSIM_SSD = "libcosim.ssd"


def _component(elements, name: str, md, fmu_name: str, ssv_name: str) -> None:
    component = etree.SubElement(elements, f"{{{SSD}}}Component", name=name,
                                 type="application/x-fmu-sharedlibrary", source=f"resources/{fmu_name}")
    connectors = etree.SubElement(component, f"{{{SSD}}}Connectors")
    for v in md.modelVariables:
        if v.causality in _KINDS:
            _connector(connectors, v.name, v.causality, _TYPES[v.type])
    bindings = etree.SubElement(component, f"{{{SSD}}}ParameterBindings")
    etree.SubElement(bindings, f"{{{SSD}}}ParameterBinding", type="application/x-ssp-parameter-set",
                     source=f"resources/{ssv_name}")


def system_structure(md, ssv_name: str, fmu_name: str, stop_time: float, step_size: float,
                     description: str = "", system_connectors: bool = True, controller=None, floor=None) -> bytes:
    """The text of an SSD for the FMU's model description ``md``; with
    ``system_connectors`` the system exposes the input and the outputs;
    ``controller``: (its model description, FMU file name, parameter file
    name, sensors, commands), a second component connected to the seat;
    ``floor``: (its model description, FMU file name, parameter file name),
    the component whose a_floor drives the seat's."""
    root = etree.Element(f"{{{SSD}}}SystemStructureDescription", nsmap={"ssd": SSD, "ssc": SSC, "osp": OSP})
    root.set("version", "1.0")
    root.set("name", md.modelName)
    if description:
        root.set("description", description)
    root.set("generationTool", "seatfmu")
    system = etree.SubElement(root, f"{{{SSD}}}System", name=SYSTEM)
    variables = [v for v in md.modelVariables if v.causality in _KINDS]
    outputs = [v for v in variables if v.causality == "output"]
    if system_connectors:
        exposed = etree.SubElement(system, f"{{{SSD}}}Connectors")
        if floor is None:
            _connector(exposed, INPUT, "input", "Real")
        for v in outputs:
            _connector(exposed, v.name, "output", _TYPES[v.type])
    elements = etree.SubElement(system, f"{{{SSD}}}Elements")
    _component(elements, COMPONENT, md, fmu_name, ssv_name)
    if controller is not None:
        c_md, c_fmu, c_ssv, _, _ = controller
        _component(elements, CONTROLLER, c_md, c_fmu, c_ssv)
    if floor is not None:
        _component(elements, FLOOR, *floor)
    if system_connectors or controller is not None or floor is not None:
        connections = etree.SubElement(system, f"{{{SSD}}}Connections")
    if floor is not None:
        etree.SubElement(connections, f"{{{SSD}}}Connection", startElement=FLOOR, startConnector=INPUT,
                         endElement=COMPONENT, endConnector=INPUT)
    elif system_connectors:  # no startElement/endElement: the system's own connector
        etree.SubElement(connections, f"{{{SSD}}}Connection", startConnector=INPUT, endElement=COMPONENT,
                         endConnector=INPUT)
    if system_connectors:
        for v in outputs:
            etree.SubElement(connections, f"{{{SSD}}}Connection", startElement=COMPONENT, startConnector=v.name,
                             endConnector=v.name)
    if controller is not None:  # by name, as the harness connects them (seatfmu.fmu.closed_loop)
        _, _, _, sensors, commands = controller
        for name in sensors:
            etree.SubElement(connections, f"{{{SSD}}}Connection", startElement=COMPONENT, startConnector=name,
                             endElement=CONTROLLER, endConnector=name)
        for name in commands:
            etree.SubElement(connections, f"{{{SSD}}}Connection", startElement=CONTROLLER, startConnector=name,
                             endElement=COMPONENT, endConnector=name)
    experiment = etree.SubElement(root, f"{{{SSD}}}DefaultExperiment", startTime="0.0", stopTime=repr(stop_time))
    annotation = etree.SubElement(etree.SubElement(experiment, f"{{{SSD}}}Annotations"), f"{{{SSC}}}Annotation",
                                  type="com.opensimulationplatform")
    algorithm = etree.SubElement(etree.SubElement(annotation, f"{{{OSP}}}Algorithm"), f"{{{OSP}}}FixedStepAlgorithm")
    algorithm.set("baseStepSize", repr(step_size))
    return etree.tostring(root, xml_declaration=True, encoding="UTF-8", pretty_print=True)


def write(path, params: dict, name: str = "parameters", description: str = "", fmu=None,
          stop_time: float = 10.0, step_size: float = 1e-3, controller=None, floor=None) -> Path:
    """Write an SSP 1.0 package of the FMU (``fmu``: its path, default the
    package's) with ``params`` (completed with the FMU's start values, so
    that the package states every parameter) as the parameter set ``name``;
    with ``controller`` (a seatfmu.fmu.closed_loop.Controller) the controller
    FMU beside it, connected (see the module); with ``floor``, a list of
    (amplitude m/s2, frequency Hz, phase rad) sines, SeatFloor.fmu drives the
    seat's a_floor."""
    from .slave import fmu_path

    target, path = path, Path(path)  # the target as given: a trailing / means a directory, refused
    fmu = Path(fmu) if fmu is not None else fmu_path()
    if not (stop_time > 0 and step_size > 0 and step_size <= stop_time):
        raise SSPError(f"{path}: need 0 < step_size <= stop_time, not step_size = {step_size}, "
                       f"stop_time = {stop_time}")
    md = model_description(fmu)
    params = resolve(params, fmu)
    ssv_name = f"{name}.ssv"
    with tempfile.TemporaryDirectory() as tmp:
        parameter_file = ssv.write(Path(tmp) / ssv_name, params, name, description, fmu=fmu)
        ssds = {"SystemStructure.ssd": True, LIBCOSIM_SSD: False}
        second = None
        if controller is not None:
            from .closed_loop import connections

            c_fmu = Path(controller.path)
            c_md = model_description(c_fmu)
            c_ssv = f"{CONTROLLER}.ssv"
            if c_fmu.name == fmu.name or c_ssv == ssv_name:
                raise SSPError(f"{path}: the controller FMU {c_fmu.name} and the seat's files share a name")
            sensors, commands = connections({v.name: v for v in md.modelVariables},
                                            {v.name: v for v in c_md.modelVariables}, c_fmu.name,
                                            int(params["damper_model"]))
            # every parameter, as the seat's file states every one of the seat's
            c_file = ssv.write(Path(tmp) / c_ssv, resolve(controller.params, c_fmu), CONTROLLER,
                               f"{c_fmu.name} in the loop", fmu=c_fmu)
            second = (c_md, c_fmu.name, c_ssv, sensors, commands)
        third = None
        if floor is not None:
            from .slave import floor_path

            if not 1 <= len(floor) <= FLOOR_COMPONENTS:
                raise SSPError(f"{path}: the floor FMU sums 1 to {FLOOR_COMPONENTS} sines, not {len(floor)}")
            f_fmu = floor_path()
            values = {}
            for i, (amplitude, frequency, phase) in enumerate(floor, 1):
                values.update({f"amplitude_{i}": amplitude, f"frequency_{i}": frequency, f"phase_{i}": phase})
            try:
                f_file = ssv.write(Path(tmp) / f"{FLOOR}.ssv", resolve(values, f_fmu), FLOOR,
                                   "the floor acceleration: a sum of sines", fmu=f_fmu)
            except ssv.SSVError as exc:
                raise SSPError(str(exc).replace(str(Path(tmp) / f"{FLOOR}.ssv"), "the floor")) from None
            third = (model_description(f_fmu), f_fmu.name, f"{FLOOR}.ssv")

        def package(partial):
            with zipfile.ZipFile(partial, "w", zipfile.ZIP_DEFLATED) as zf:
                for ssd_name, system_connectors in ssds.items():
                    zf.writestr(ssd_name, system_structure(md, ssv_name, fmu.name, stop_time, step_size, description,
                                                           system_connectors, second, third))
                zf.write(fmu, f"resources/{fmu.name}")
                zf.write(parameter_file, f"resources/{ssv_name}")
                if second is not None:
                    zf.write(controller.path, f"resources/{second[1]}")
                    zf.write(c_file, f"resources/{c_ssv}")
                if third is not None:
                    zf.write(f_fmu, f"resources/{f_fmu.name}")
                    zf.write(f_file, f"resources/{FLOOR}.ssv")

        # the package whole or the target untouched; never over a directory, device or FIFO
        return results.write_file(target, package)
