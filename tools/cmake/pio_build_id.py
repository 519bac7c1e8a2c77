"""pio_build_id.py — PlatformIO pre-script: the build id of tools/cmake/build_id.cmake, as -DSYNHAND_BUILD_ID.

Run alone (python3 tools/cmake/pio_build_id.py) it prints the id, so the two build paths can be
compared.
"""
import hashlib
import os
import sys


def hashed_files(root):
    """The sources that make up an image, as sorted repository-relative paths."""
    out = []
    for folder, exts, recursive in (
        ("firmware/core", (".h", ".cpp"), True),
        ("firmware/avr", (".h", ".cpp", ".S"), False),
        ("firmware/boards", (".h",), False),
    ):
        base = os.path.join(root, folder)
        for dirpath, dirnames, filenames in os.walk(base):
            for name in filenames:
                if name.endswith(exts):
                    out.append(os.path.relpath(os.path.join(dirpath, name), root).replace(os.sep, "/"))
            if not recursive:
                dirnames[:] = []
    return sorted(out)


def build_id(root):
    manifest = ""
    for rel in hashed_files(root):
        with open(os.path.join(root, rel), "rb") as f:
            manifest += "%s %s\n" % (rel, hashlib.sha256(f.read()).hexdigest())
    return "0x" + hashlib.sha256(manifest.encode()).hexdigest()[:8]


try:
    Import("env")  # noqa: F821 — provided by PlatformIO's SCons environment
except NameError:
    if __name__ == "__main__":
        print(build_id(os.path.abspath(os.path.join(os.path.dirname(sys.argv[0]), "..", ".."))))
else:
    env.Append(CPPDEFINES=[("SYNHAND_BUILD_ID", build_id(env.subst("$PROJECT_DIR")))])  # noqa: F821
