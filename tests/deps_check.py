#!/usr/bin/env python3
"""The install script covers the tests (issue 20: numpy was on every developer's machine and not
in scripts/install-deps.sh, so a fresh clone failed one test).

  deps_check.py SOURCE_DIR BUILDS

BUILDS: the comma-separated parts of scripts/install-deps.needs this build needs (all, render,
gui; web entries are listed but never checked here). Fails (exit 1, one line per problem) when
  - an entry of install-deps.needs is missing here (a module that does not import, a program not
    on PATH),
  - install-deps.sh does not name the entry's package, or dpkg says another package provides it,
  - a test (or a script a test calls) imports a module or looks for a program that
    install-deps.needs does not list.
"""
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

DEBIAN_BIN = ["/usr/bin", "/usr/sbin", "/bin", "/sbin"]


def install_packages(script):
    """The words of the pkgs=( ... ) array of install-deps.sh, comments left out."""
    text = script.read_text()
    m = re.search(r"^pkgs=\((.*?)^\)", text, re.S | re.M)
    if not m:
        sys.exit(f"deps_check: {script}: no pkgs=( ... ) array")
    words = []
    for line in m.group(1).splitlines():
        words += line.split("#", 1)[0].split()
    return set(words)


def read_needs(path):
    needs = []
    for n, line in enumerate(path.read_text().splitlines(), 1):
        line = line.split("#", 1)[0].split()
        if not line:
            continue
        if len(line) != 4 or line[0] not in ("python", "program"):
            sys.exit(f"deps_check: {path}:{n}: expected 'python|program NAME PACKAGE BUILD'")
        needs.append(tuple(line))
    return needs


def dpkg_owners(paths):
    """{path: package} for the paths dpkg installed (each as given, else its real path), in one
    call of dpkg-query; empty without dpkg."""
    if not shutil.which("dpkg-query"):
        return {}
    asked = {p: {p, os.path.realpath(p)} for p in paths}
    r = subprocess.run(["dpkg-query", "-S"] + sorted(set().union(*asked.values())),
                       capture_output=True, text=True)
    found = {}
    for line in r.stdout.splitlines():
        if ": " in line and not line.startswith("diversion"):
            pkgs, path = line.split(": ", 1)
            found.setdefault(path.strip(), pkgs.split(",")[0].split(":")[0].strip())
    out = {}
    for p, candidates in asked.items():
        for c in (p, os.path.realpath(p)):  # /usr/bin/python3 is a link, slurmctld an alternative
            if c in found:
                out[p] = found[c]
                break
    return out


def dependency_graph():
    """{package: the packages it depends on} for every installed package, in one call."""
    r = subprocess.run(["dpkg-query", "-W", "-f=${Package}\t${Depends},${Pre-Depends}\n"],
                       capture_output=True, text=True)
    graph = {}
    for line in r.stdout.splitlines():
        name, _, deps = line.partition("\t")
        graph[name] = {d.split()[0].split(":")[0] for d in deps.replace("|", ",").split(",")
                       if d.strip()}
    return graph


def pulled_in(package, graph, depth=3):
    """The packages `package` pulls in, to `depth` levels (python3 -> python3.11 -> minimal)."""
    seen, layer = set(), {package}
    for _ in range(depth):
        layer = set().union(*(graph.get(p, set()) for p in layer)) - seen
        seen |= layer
    return seen


def located(kind, name):
    """Where this machine has it (a Debian location for a program), or None."""
    if kind == "program":
        return shutil.which(name, path=os.pathsep.join(DEBIAN_BIN))
    code = f"import importlib, sys; m = importlib.import_module({name!r}); print(m.__file__)"
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    return r.stdout.strip() if r.returncode == 0 else None


def check_entries(needs, packages, builds):
    problems, where = [], {}
    for kind, name, package, build in needs:
        if build not in builds:
            continue
        if package not in packages:
            problems.append(f"{kind} {name}: scripts/install-deps.sh does not install {package}")
        where[(kind, name)] = located(kind, name)
        if where[(kind, name)] is None:
            what = "does not import" if kind == "python" else "is not in " + ":".join(DEBIAN_BIN)
            problems.append(f"{kind} {name} {what} (scripts/install-deps.sh installs {package})")
    owners = dpkg_owners([w for w in where.values() if w])
    graph = dependency_graph() if owners else {}
    for kind, name, package, build in needs:
        owner = owners.get(where.get((kind, name)))
        if owner and owner != package and owner not in pulled_in(package, graph):
            problems.append(f"{kind} {name}: {where[(kind, name)]} comes from {owner}, "
                            f"not from {package}")
    return problems


def scanned_files(source):
    """The tests' files and the scripts/ files they name."""
    tests = source / "tests"
    files = [p for p in tests.rglob("*") if p.is_file() and
             (p.suffix in (".py", ".sh", ".cpp", ".hpp", ".cmake") or p.name == "CMakeLists.txt")]
    named = set()
    for p in files:
        if p.suffix not in (".sh", ".cmake") and p.name != "CMakeLists.txt":
            continue  # what ctest runs names its scripts in CMake or in a test's shell script
        named |= set(re.findall(r"scripts/([\w.-]+\.(?:sh|py))", p.read_text(errors="replace")))
    return files + [source / "scripts" / n for n in sorted(named) if (source / "scripts" / n).exists()]


IMPORT = re.compile(r"^\s*(?:import\s+([\w., ]+)|from\s+([\w.]+)\s+import\b)", re.M)
INLINE_IMPORT = re.compile(r"python3?\s+-c\s+[\"']import\s+([\w., ]+)")
COMMAND_V = re.compile(r"command -v\s+\"?([\w.+-]+)")
FOR_COMMAND_V = re.compile(r"for (\w+) in ([\w .+-]+); do\s*\n\s*command -v \"?\$\1")
FIND_PROGRAM = re.compile(r"find_program\(\s*\w+\s+([\w.+-]+)")
SHELL_BUILTINS = {"command", "exec", "cd", "test", "echo", "true", "false"}
CXX_COMMAND = re.compile(r"\b(?:popen|system|run)\(\(?\"([a-z][\w.+-]*)\s")


def used(files):
    modules, programs = {}, {}
    for p in files:
        text = p.read_text(errors="replace")
        if p.suffix in (".py", ".sh"):
            for a, b in IMPORT.findall(text) + [(m, "") for m in INLINE_IMPORT.findall(text)]:
                for mod in ([b] if b else [x.split(" as ")[0].strip() for x in a.split(",")]):
                    if mod and mod.split(".")[0] not in sys.stdlib_module_names:
                        modules.setdefault(mod, p)
        for prog in COMMAND_V.findall(text) + FIND_PROGRAM.findall(text):
            programs.setdefault(prog, p)
        for _, words in FOR_COMMAND_V.findall(text):
            for prog in words.split():
                programs.setdefault(prog, p)
        if p.suffix == ".cpp":
            for prog in set(CXX_COMMAND.findall(text)) - SHELL_BUILTINS:
                programs.setdefault(prog, p)
    return modules, programs


def main():
    source, builds = Path(sys.argv[1]), set(sys.argv[2].split(",")) | {"all"}
    needs = read_needs(source / "scripts" / "install-deps.needs")
    problems = check_entries(needs, install_packages(source / "scripts" / "install-deps.sh"),
                             builds)
    listed = {(kind, name) for kind, name, _, _ in needs}
    modules, programs = used(scanned_files(source))
    for mod, where in sorted(modules.items()):
        if ("python", mod) not in listed:
            problems.append(f"{where}: imports {mod}, which scripts/install-deps.needs does not list")
    for prog, where in sorted(programs.items()):
        if ("program", prog) not in listed:
            problems.append(f"{where}: uses {prog}, which scripts/install-deps.needs does not list")
    for p in problems:
        print(f"deps_check: {p}")
    print(f"deps_check: {len(needs)} entries, {len(modules)} modules and {len(programs)} programs "
          f"used by the tests, {len(problems)} problems")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
