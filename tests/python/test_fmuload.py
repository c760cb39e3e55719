"""tests/include/fmuload.h, the FMU loader and model-description scan of the native harnesses
(tests/cosim/loop_driver.c, tests/native/fmu_harness.c, tests/platforms/describe.c,
bench/fmu_bench.c), through tests/native/md_lookup.c:

* its name -> valueReference lookup gives, for every variable of both FMUs' FMI 2.0 and FMI 3.0
  descriptions, the valueReference fmpy reads;
* an unknown name, a duplicated name, a malformed valueReference, a file without
  <ModelVariables>, malformed markup and a missing file are errors with a message and exit
  status 2; comments, CDATA, processing instructions, either quote, entities and elements
  outside <ModelVariables> or without a valueReference do not confuse it;
* every harness compiles warning-free (-std=c99 -Wall -Wextra -Werror) with each installed
  compiler of tests/platforms/run.py (cc; x86_64-w64-mingw32-gcc and aarch64-linux-gnu-gcc
  when installed) for the platforms it runs on;
* loop_driver refuses a plant description that lacks one of the variables it exchanges.
"""
import pathlib
import shutil
import subprocess
import zipfile

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
LOOKUP = ROOT / "tests" / "native" / "md_lookup.c"
CFLAGS = ["-std=c99", "-Wall", "-Wextra", "-Werror"]


@pytest.fixture(scope="module")
def lookup(tmp_path_factory):
    cc = shutil.which("cc") or shutil.which("gcc")
    if cc is None:
        pytest.fail("no C compiler: apt-get install -y gcc")
    exe = tmp_path_factory.mktemp("fmuload") / "md_lookup"
    r = subprocess.run([cc, "-O1", *CFLAGS, "-o", str(exe), str(LOOKUP)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    return exe


def run(exe, xml: pathlib.Path, *names):
    r = subprocess.run([str(exe), str(xml), *names], capture_output=True, text=True)
    found = dict(line.split("\t") for line in r.stdout.splitlines())
    return r.returncode, {k: int(v) for k, v in found.items()}, r.stderr


def archives(plant_fmu, controller_fmu):
    out = []
    for fmu in (plant_fmu, controller_fmu):
        fmu = pathlib.Path(fmu)
        out.append(fmu)
        fmi3 = fmu.parent / "fmi3" / fmu.name
        if fmi3.exists():
            out.append(fmi3)
    return out


def test_every_variable_has_fmpys_value_reference(lookup, plant_fmu, controller_fmu, tmp_path):
    from fmpy import read_model_description
    versions = set()
    for fmu in archives(plant_fmu, controller_fmu):
        md = read_model_description(str(fmu))
        versions.add(md.fmiVersion)
        xml = tmp_path / f"{fmu.parent.name}-{fmu.stem}.xml"
        with zipfile.ZipFile(fmu) as z:
            xml.write_bytes(z.read("modelDescription.xml"))
        want = {v.name: v.valueReference for v in md.modelVariables}
        assert len(want) > 10, fmu
        code, got, err = run(lookup, xml, *want)
        assert code == 0, err
        assert got == want, fmu
    assert versions == {"2.0", "3.0"}, "dist/fmi3/ is missing: both FMI versions are compared"


def test_the_names_the_loop_exchanges(lookup, plant_fmu, controller_fmu, tmp_path):
    """The variables tests/cosim/loop_driver.c looks up, in both FMI versions."""
    names = {"VehiclePassenger": ["zr1", "zr4", "F1", "F4", "sensor.a1", "sensor.a4", "head1.az"],
             "HinfController": ["a1", "a4", "F1", "F4", "design", "force_limit"]}
    seen = {}
    for fmu in archives(plant_fmu, controller_fmu):
        xml = tmp_path / "md.xml"
        with zipfile.ZipFile(fmu) as z:
            xml.write_bytes(z.read("modelDescription.xml"))
        code, got, err = run(lookup, xml, *names[fmu.stem])
        assert code == 0, err
        assert seen.setdefault(fmu.stem, got) == got, "the FMI 2.0 and 3.0 value references differ"
    assert seen["VehiclePassenger"]["head1.az"] == 23
    assert seen["HinfController"]["design"] == 8


MD = """<?xml version="1.0" encoding="UTF-8"?>
<!-- <ScalarVariable name="x" valueReference="99"/> in a comment -->
<fmiModelDescription fmiVersion="3.0" modelName="m" instantiationToken="{t}">
  <TypeDefinitions>
    <EnumerationType name="E"><Item name="x" value="1"/></EnumerationType>
    <Float64Type name="T" valueReference="42"/>
  </TypeDefinitions>
  <?pi <Float64 name="x" valueReference="98"/> ?>
  <ModelVariables>
    <Float64 name="x" valueReference="3" description="a &gt; b, 'quoted' &amp; > too"/>
    <Float64 name = 'y'  valueReference = '4' />
    <Float64
      name="sensor.a1"
      valueReference="60">
      <Dimension valueReference="3"/>
      <Alias name="alias.of.a1"/>
    </Float64>
    <Float64 name="&quot;q&quot;&lt;&#x3B1;&#946;" valueReference="7"/>
    <Int64 name="big" valueReference="4294967295"/>
    <Int64 name="empty" valueReference=""/>
    <Int64 name="neg" valueReference="-1"/>
    <Int64 name="huge" valueReference="4294967296"/>
    <Int64 name="twice" valueReference="5"/>
    <Int64 name="twice" valueReference="6"/>
    <Float64 name="noref"/>
    <![CDATA[ <Float64 name="cdata" valueReference="9"/> ]]>
  </ModelVariables>
  <ModelStructure><Output valueReference="3"/></ModelStructure>
</fmiModelDescription>
"""


@pytest.fixture
def synthetic(tmp_path):
    p = tmp_path / "modelDescription.xml"
    p.write_text(MD, encoding="utf-8")
    return p


def test_scan_reads_quotes_entities_and_nested_elements(lookup, synthetic):
    code, got, err = run(lookup, synthetic, "x", "y", "sensor.a1", '"q"<\u03b1\u03b2', "big")
    assert code == 0, err
    assert got == {"x": 3, "y": 4, "sensor.a1": 60, '"q"<\u03b1\u03b2': 7, "big": 4294967295}


@pytest.mark.parametrize("name, message", [
    ("nope", 'no model variable called "nope"'),
    ("alias.of.a1", 'no model variable called "alias.of.a1"'),  # no valueReference
    ("noref", 'no model variable called "noref"'),
    ("cdata", 'no model variable called "cdata"'),
    ("E", 'no model variable called "E"'),
    ("T", 'no model variable called "T"'),  # outside <ModelVariables>
    ("twice", 'two model variables are called "twice"'),
    ("empty", 'variable "empty": valueReference "" is not an unsigned 32-bit integer'),
    ("neg", 'variable "neg": valueReference "-1" is not an unsigned 32-bit integer'),
    ("huge", 'variable "huge": valueReference "4294967296" is not an unsigned 32-bit integer'),
])
def test_scan_errors_name_the_file_and_the_variable(lookup, synthetic, name, message):
    code, got, err = run(lookup, synthetic, "x", name)
    assert code == 2
    assert got == {"x": 3}, "the other names are still looked up"
    assert f"{synthetic}: {message}" in err, err


HEAD = "<fmiModelDescription><ModelVariables>"


@pytest.mark.parametrize("text, message", [
    ('<fmiModelDescription><Float64 name="x" valueReference="1"/></fmiModelDescription>',
     "no <ModelVariables> element"),
    (HEAD + '<Float64 name="x" valueReference="1"', f"malformed markup at byte {len(HEAD)}"),
    (HEAD + '<Float64 name=x valueReference="1"/>', f"malformed markup at byte {len(HEAD)}"),
    (HEAD + '<Float64 name="x" valueReference="1/>', f"malformed markup at byte {len(HEAD)}"),
    (HEAD + '<!-- <Float64 name="x" valueReference="1"/>', "unterminated comment"),
])
def test_malformed_descriptions_are_errors(lookup, tmp_path, text, message):
    p = tmp_path / "bad.xml"
    p.write_text(text)
    code, got, err = run(lookup, p, "x")
    assert (code, got) == (2, {})
    assert message in err, err


def test_missing_file_is_an_error(lookup, tmp_path):
    code, _, err = run(lookup, tmp_path / "absent.xml", "x")
    assert code == 2
    assert "cannot open the model description" in err


# which harness runs where (tests/platforms/run.py compiles loop_driver.c and describe.c for
# every platform; the others are linux64 programs)
SOURCES = {
    "tests/cosim/loop_driver.c": ("cc", "x86_64-w64-mingw32-gcc", "aarch64-linux-gnu-gcc"),
    "tests/platforms/describe.c": ("cc", "x86_64-w64-mingw32-gcc", "aarch64-linux-gnu-gcc"),
    "tests/native/md_lookup.c": ("cc", "x86_64-w64-mingw32-gcc", "aarch64-linux-gnu-gcc"),
    "tests/native/fmu_harness.c": ("cc",),
    "bench/fmu_bench.c": ("cc",),
}


@pytest.mark.parametrize("compiler", ["cc", "x86_64-w64-mingw32-gcc", "aarch64-linux-gnu-gcc"])
def test_harnesses_compile_without_warnings(compiler, tmp_path):
    if shutil.which(compiler) is None:
        pytest.skip(f"{compiler} is not installed")
    built = 0
    for src, compilers in SOURCES.items():
        if compiler not in compilers:
            continue
        r = subprocess.run([compiler, "-O2", *CFLAGS, "-c", "-o", str(tmp_path / "x.o"), str(ROOT / src)],
                           capture_output=True, text=True)
        assert r.returncode == 0 and r.stderr == "", f"{compiler} {src}:\n{r.stderr}"
        built += 1
    assert built >= 3


def test_loop_driver_refuses_a_description_without_its_variables(native_fmus, tmp_path):
    import sys
    sys.path.insert(0, str(ROOT / "tests"))
    from cosim import native
    plant, ctl = native_fmus
    exe = native.compile_driver(tmp_path)
    edited = tmp_path / "modelDescription.xml"
    edited.write_text(plant.description.read_text(encoding="utf-8").replace('name="head1.az"', 'name="head1.az0"'),
                      encoding="utf-8")
    road = tmp_path / "road.f64"
    road.write_bytes(bytes(8 * 4 * 10))
    args = native.driver_args(plant.lib, edited, plant.guid, ctl.lib, ctl.description, ctl.guid,
                              ctl.resource_uri, "Passenger", 0.0, road, 10, tmp_path / "out.f64", plant.outputs)
    r = subprocess.run([str(exe), *args], capture_output=True, text=True)
    assert r.returncode == 2
    assert f'{edited}: no model variable called "head1.az"' in r.stderr, r.stderr
    # the same arguments with the FMU's own description run
    args[1] = str(plant.description)
    r = subprocess.run([str(exe), *args], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert native.parse_summary(r.stdout)["steps"] == 10
