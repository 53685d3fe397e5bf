"""bench/README.md quotes figures from bench/results: every results file it names is there, and
no results file or doc names a path of the machine it was made on."""
import os
import re

from conftest import REPO_ROOT

BENCH = os.path.join(REPO_ROOT, "bench")


def _cited_results(text):
    """The results/*.csv names in text, {a,b} alternatives expanded, <machine> templates left out."""
    names = set()
    for match in re.finditer(r"results/([\w.{},<>-]+?\.csv)", text):
        name = match.group(1)
        if "<" in name:
            continue
        braces = re.search(r"\{([^}]*)\}", name)
        alternatives = braces.group(1).split(",") if braces else [""]
        for alternative in alternatives:
            names.add(name[: braces.start()] + alternative + name[braces.end() :] if braces else name)
    return names


def test_every_results_file_the_bench_readme_names_exists():
    text = open(os.path.join(BENCH, "README.md")).read()
    names = _cited_results(text)
    assert len(names) > 20, "the README names the results it quotes"
    missing = sorted(n for n in names if not os.path.isfile(os.path.join(BENCH, "results", n)))
    assert not missing, f"bench/README.md names results that are not in bench/results: {missing}"


def test_the_expansion_reads_braces_and_skips_templates():
    text = "`results/m-{core,net}.csv`, results/<machine>-core.csv and results/m-curve.csv"
    assert _cited_results(text) == {"m-core.csv", "m-net.csv", "m-curve.csv"}


def test_no_results_file_or_doc_names_a_path_of_the_machine():
    paths = [os.path.join(BENCH, "results", n) for n in os.listdir(os.path.join(BENCH, "results"))]
    paths += [os.path.join(BENCH, "README.md"), os.path.join(REPO_ROOT, "README.md")]
    docs = os.path.join(REPO_ROOT, "docs")
    paths += [os.path.join(docs, n) for n in os.listdir(docs) if n.endswith(".md")]
    machine_path = re.compile(r"(?<![\w.])/(?:work|home|root|Users)/")
    found = [p for p in paths if os.path.isfile(p) and machine_path.search(open(p, errors="replace").read())]
    assert not found, f"paths of a machine in: {[os.path.relpath(p, REPO_ROOT) for p in found]}"
