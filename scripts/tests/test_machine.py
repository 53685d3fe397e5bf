"""What a run records of its machine (DIR/timing.json, bench/run's stamp)."""
from arena_experiments.machine import cpu_model

TWO_PROCESSORS = """processor\t: 0
vendor_id\t: AuthenticAMD
cpu family\t: 25
model\t\t: 1
model name\t: AMD EPYC
microcode\t: 0x1000065

processor\t: 1
cpu family\t: 26
model\t\t: 17
model name\t: Other
microcode\t: 0x2
"""


def test_the_processor_is_named_with_its_family_model_and_microcode(tmp_path):
    info = tmp_path / "cpuinfo"
    info.write_text(TWO_PROCESSORS)
    assert cpu_model(str(info)) == "AMD EPYC (cpu family 25, model 1, microcode 0x1000065)"


def test_a_processor_without_those_fields_keeps_its_name_alone(tmp_path):
    info = tmp_path / "cpuinfo"
    info.write_text("processor\t: 0\nmodel name\t: Some core\nBogoMIPS\t: 50.00\n")
    assert cpu_model(str(info)) == "Some core"
