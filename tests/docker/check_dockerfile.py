#!/usr/bin/env python3
"""Keeps docker/Dockerfile honest without a Docker engine (none runs on CI machines).

Checks: every `COPY --from=build /src/...` source exists in this build tree (with /src/build/release mapped
to the CMake build dir and /src to the source dir); both stages call scripts/install-deps (the single package
list); and every shared library the copied binaries link directly (ELF NEEDED) comes from a package that
`scripts/install-deps --runtime` installs.
Usage: check_dockerfile.py SOURCE_DIR BUILD_DIR
"""
import os
import re
import subprocess
import sys


def main() -> int:
    src, build = sys.argv[1], sys.argv[2]
    text = open(os.path.join(src, "docker", "Dockerfile")).read()
    errors = []
    copied_binaries = []
    for m in re.finditer(r"^COPY --from=build (\S+) (\S+)", text, re.M):
        path = m.group(1)
        if path.startswith("/src/build/release/"):
            local = os.path.join(build, path[len("/src/build/release/"):])
        elif path.startswith("/src/"):
            local = os.path.join(src, path[len("/src/"):])
        else:
            errors.append(f"{path}: COPY source outside /src")
            continue
        if not os.path.exists(local):
            errors.append(f"{path}: not in the build tree ({local})")
        elif os.path.isfile(local) and os.access(local, os.X_OK):
            copied_binaries.append(local)
    if text.count("install-deps") < 2:
        errors.append("both stages must run scripts/install-deps")
    if "-DCMAKE_BUILD_TYPE=Release" not in text:
        errors.append("the build stage must build Release, like make build")
    runtime = set(subprocess.run([os.path.join(src, "scripts", "install-deps"), "--runtime", "--list"],
                                 check=True, capture_output=True, text=True).stdout.split())
    for binary in copied_binaries:
        dyn = subprocess.run(["readelf", "-d", binary], check=True, capture_output=True, text=True).stdout
        for lib in re.findall(r"\(NEEDED\)\s+Shared library: \[(.+?)\]", dyn):
            path = next((line.split("=>")[1].split()[0] for line in subprocess.run(
                ["ldd", binary], capture_output=True, text=True).stdout.splitlines()
                if line.strip().startswith(lib + " ") and "=>" in line), None)
            if path is None:
                continue  # the dynamic loader itself
            owner = subprocess.run(["dpkg", "-S", os.path.realpath(path)], capture_output=True, text=True)
            if owner.returncode != 0:
                owner = subprocess.run(["dpkg", "-S", path], capture_output=True, text=True)
            pkg = owner.stdout.split(":")[0].strip() if owner.returncode == 0 else "?"
            if pkg in ("libc6", "libgcc-s1"):
                continue  # essential packages of every Debian image
            if pkg not in runtime:
                errors.append(f"{os.path.basename(binary)} needs {lib} from package {pkg}, "
                              "which `install-deps --runtime` does not install")
    for e in errors:
        print("Dockerfile:", e)
    print(f"{len(copied_binaries)} binaries checked, {len(errors)} problems")
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main())
