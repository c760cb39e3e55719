"""Builds dist/ClosedLoop.ssp, the paper's closed loop as an SSP 1.0 archive.

    .venv/bin/python tests/cosim/ssp.py [--dist dist] [--out dist/ClosedLoop.ssp]

Archive (zip, deterministic: sorted entries, 1980-01-01 timestamps, deflate):

    SystemStructure.ssd      default variant: the Passenger design
    SeatPosition.ssd         variant: the SeatPosition design   (SSP 1.0 allows further .ssd
    VehicleCoG.ssd           variant: the VehicleCoG design      files as variants)
    resources/VehiclePassenger.fmu, resources/HinfController.fmu
    resources/Passenger.ssv, resources/SeatPosition.ssv, resources/VehicleCoG.ssv
        the controller parameter set of each design (design, sample_period, force_limit)

Each .ssd holds both FMUs as components (with the connectors used: plant.head1.az too, an
unconnected output that fmpy's SSP runner records), the eight connections plant.sensor.a{i} ->
controller.a{i}, controller.F{i} -> plant.F{i}, a ParameterBinding of the controller to its
design's .ssv, and a DefaultExperiment 0..10 s with the OSP fixed-step (1 ms) annotation
libcosim reads. The road inputs zr1..zr4 are not connected (the masters feed them, see
masters.py); ``road_inputs=True`` (tests only) adds system-level inputs zr1..zr4 connected to
the plant, which fmpy's SSP runner can drive through its ``input`` argument (libcosim cannot
parse connections from the system itself, so the shipped archive has none).

Written in Python rather than as a `packaging ssp` subcommand: the archive is consumed only by
the Python masters and validated with fmpy's bundled SSP 1.0 schemas in the same test run, it
needs no Rust XML code or new crate dependencies, and it stays beside its tests.
"""
from __future__ import annotations

import argparse
import pathlib
import sys
import zipfile
from xml.sax.saxutils import quoteattr

NS = ('xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription" '
      'xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon" '
      'xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues"')
SSV_NS = 'xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues"'
OSP_NS = "http://opensimulationplatform.com/SSP/OSPAnnotations"

DESIGNS = {"Passenger": 1, "SeatPosition": 2, "VehicleCoG": 3, "Occupants": 4}
DEFAULT_DESIGN = "Passenger"
STEP = 0.001
PLANT, CONTROLLER = "plant", "controller"
PLANT_FMU, CONTROLLER_FMU = "VehiclePassenger.fmu", "HinfController.fmu"


def ssv(design: str, sample_period: float = STEP, force_limit: float = 0.0) -> str:
    """The controller's parameter set of one design (names relative to the component)."""
    return f"""<?xml version="1.0" encoding="UTF-8"?>
<ssv:ParameterSet {SSV_NS} version="1.0" name="{design}">
  <ssv:Parameters>
    <ssv:Parameter name="design">
      <ssv:Integer value="{DESIGNS[design]}"/>
    </ssv:Parameter>
    <ssv:Parameter name="sample_period">
      <ssv:Real value="{sample_period!r}" unit="s"/>
    </ssv:Parameter>
    <ssv:Parameter name="force_limit">
      <ssv:Real value="{force_limit!r}" unit="N"/>
    </ssv:Parameter>
  </ssv:Parameters>
</ssv:ParameterSet>
"""


def _connector(name, kind):
    return f'          <ssd:Connector name={quoteattr(name)} kind="{kind}"><ssc:Real/></ssd:Connector>'


def ssd(design: str = DEFAULT_DESIGN, road_inputs: bool = False, stop_time: float = 10.0) -> str:
    """One SystemStructure description of the closed loop with ``design``'s parameter set."""
    wheels = range(1, 5)
    plant_conn = [_connector(f"sensor.a{i}", "output") for i in wheels]
    plant_conn.append(_connector("head1.az", "output"))  # recorded by fmpy's SSP runner
    plant_conn += [_connector(f"F{i}", "input") for i in wheels]
    if road_inputs:
        plant_conn += [_connector(f"zr{i}", "input") for i in wheels]
    ctl_conn = [_connector(f"a{i}", "input") for i in wheels]
    ctl_conn += [_connector(f"F{i}", "output") for i in wheels]
    conns = [f'      <ssd:Connection startElement="{PLANT}" startConnector="sensor.a{i}" '
             f'endElement="{CONTROLLER}" endConnector="a{i}"/>' for i in wheels]
    conns += [f'      <ssd:Connection startElement="{CONTROLLER}" startConnector="F{i}" '
              f'endElement="{PLANT}" endConnector="F{i}"/>' for i in wheels]
    sys_conn = ""
    if road_inputs:
        sys_conn = ("    <ssd:Connectors>\n" +
                    "\n".join(f'      <ssd:Connector name="zr{i}" kind="input"><ssc:Real/></ssd:Connector>'
                              for i in wheels) + "\n    </ssd:Connectors>\n")
        conns += [f'      <ssd:Connection startConnector="zr{i}" endElement="{PLANT}" endConnector="zr{i}"/>'
                  for i in wheels]
    nl = "\n"
    return f"""<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription {NS} xmlns:osp="{OSP_NS}" version="1.0" name="ClosedLoop-{design}" generationTool="tests/cosim/ssp.py">
  <ssd:System name="ClosedLoop" description="Suzuki &amp; Takahashi's active suspension closed loop: plant sensor.a1..4 to the H-infinity controller, its forces F1..4 back to the plant; road zr1..4 fed by the master">
{sys_conn}    <ssd:Elements>
      <ssd:Component name="{PLANT}" source="resources/{PLANT_FMU}" type="application/x-fmu-sharedlibrary">
        <ssd:Connectors>
{nl.join(plant_conn)}
        </ssd:Connectors>
      </ssd:Component>
      <ssd:Component name="{CONTROLLER}" source="resources/{CONTROLLER_FMU}" type="application/x-fmu-sharedlibrary">
        <ssd:Connectors>
{nl.join(ctl_conn)}
        </ssd:Connectors>
        <ssd:ParameterBindings>
          <ssd:ParameterBinding source="resources/{design}.ssv"/>
        </ssd:ParameterBindings>
      </ssd:Component>
    </ssd:Elements>
    <ssd:Connections>
{nl.join(conns)}
    </ssd:Connections>
  </ssd:System>
  <ssd:DefaultExperiment startTime="0.0" stopTime="{stop_time!r}">
    <ssd:Annotations>
      <ssc:Annotation type="com.opensimulationplatform">
        <osp:Algorithm>
          <osp:FixedStepAlgorithm baseStepSize="{STEP!r}"/>
        </osp:Algorithm>
      </ssc:Annotation>
    </ssd:Annotations>
  </ssd:DefaultExperiment>
</ssd:SystemStructureDescription>
"""


def entries(plant_fmu, controller_fmu, road_inputs=False):
    """Archive entries name -> bytes."""
    e = {"SystemStructure.ssd": ssd(DEFAULT_DESIGN, road_inputs).encode()}
    for d in DESIGNS:
        if d != DEFAULT_DESIGN:
            e[f"{d}.ssd"] = ssd(d, road_inputs).encode()
        e[f"resources/{d}.ssv"] = ssv(d).encode()
    e[f"resources/{PLANT_FMU}"] = pathlib.Path(plant_fmu).read_bytes()
    e[f"resources/{CONTROLLER_FMU}"] = pathlib.Path(controller_fmu).read_bytes()
    return e


def build(out, plant_fmu, controller_fmu, road_inputs=False):
    """Writes the archive ``out`` (via a temporary file and a rename); returns its path."""
    out = pathlib.Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(out.name + ".tmp")
    with zipfile.ZipFile(tmp, "w") as z:
        for name, data in sorted(entries(plant_fmu, controller_fmu, road_inputs).items()):
            info = zipfile.ZipInfo(name, date_time=(1980, 1, 1, 0, 0, 0))
            info.compress_type = zipfile.ZIP_DEFLATED
            info.external_attr = 0o644 << 16
            z.writestr(info, data, compresslevel=6)
    tmp.replace(out)
    return out


def main(argv=None):
    root = pathlib.Path(__file__).resolve().parents[2]
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dist", default=str(root / "dist"), help="folder of the two .fmu (default dist/)")
    ap.add_argument("--out", default=None, help="archive to write (default DIST/ClosedLoop.ssp)")
    a = ap.parse_args(argv)
    dist = pathlib.Path(a.dist)
    plant, ctl = dist / PLANT_FMU, dist / CONTROLLER_FMU
    for p in (plant, ctl):
        if not p.exists():
            print(f"error: {p} is missing; build the FMUs first (bash scripts/build.sh)", file=sys.stderr)
            return 2
    out = build(a.out or dist / "ClosedLoop.ssp", plant, ctl)
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
