#!/usr/bin/env python3
"""ctest arch.includes: the parts' include rules (docs/architecture.md).

    head/          never includes display/ (nor display/ head/): the two
                   programs meet only in common/
    common/ core   (common/*.hpp|cpp) includes no Vulkan, GLFW or ZeroMQ
                   header and nothing of common/gpu/ or common/net/
    common/**      includes nothing of display/ or head/
    common/gpu/    includes no ZeroMQ header and nothing of common/net/
    common/net/    includes no Vulkan or GLFW header and nothing of common/gpu/

and one rule beside them: head/ calls no vkDestroy*/vkFree* (what it creates
sits in the owners of common/gpu, which destroy it).

Prints FILE:LINE for every include that breaks a rule and exits 1; exits 0
when there is none. Plain Python 3, no third-party modules.

Usage: check_includes.py [SOURCE_ROOT]     check a tree (default: this checkout)
       check_includes.py --self-test       plant one bad include per rule in a
                                           temporary tree and expect each named
"""
import os
import re
import sys
import tempfile

SOURCE_EXTENSIONS = (".hpp", ".cpp", ".h", ".hh", ".cc", ".inl")
INCLUDE = re.compile(r'^\s*#\s*include\s*([<"])([^>"]+)[>"]')

VULKAN = re.compile(r"^vulkan/")
GLFW = re.compile(r"^GLFW/")
ZEROMQ = re.compile(r"^(zmq\.h|zmq\.hpp|zmq_addon\.hpp|zmq_utils\.h)$")
RAW_DESTROY = re.compile(r"\bvk(Destroy|Free)[A-Z]\w*\s*\(")


def part_of(path):
    """The part a file (relative path, '/'-separated) belongs to, or None."""
    top = path.split("/", 1)[0]
    if top in ("head", "display"):
        return top
    if path.startswith("common/gpu/"):
        return "common/gpu"
    if path.startswith("common/net/"):
        return "common/net"
    if top == "common":
        return "common" if path.count("/") == 1 else "common/other"
    return None


def violations(part, header):
    """Why `part` may not include `header` (empty when it may)."""
    why = []
    if part == "head" and header.startswith("display/"):
        why.append("head/ must not include display/ (the programs meet only in common/)")
    if part == "display" and header.startswith("head/"):
        why.append("display/ must not include head/ (the programs meet only in common/)")
    if part is not None and part.startswith("common") and header.startswith(("display/", "head/")):
        why.append("common/ must not include display/ or head/ (arrows run display -> common, head -> common)")
    if part == "common":
        if VULKAN.match(header) or GLFW.match(header) or ZEROMQ.match(header):
            why.append("the pure common part includes no Vulkan, GLFW or ZeroMQ header "
                       "(those belong to common/gpu, common/net)")
        if header.startswith(("common/gpu/", "common/net/")):
            why.append("the pure common part must not include common/gpu/ or common/net/")
    if part == "common/gpu" and (ZEROMQ.match(header) or header.startswith("common/net/")):
        why.append("common/gpu/ uses no ZeroMQ (that is common/net)")
    if part == "common/net" and (VULKAN.match(header) or GLFW.match(header) or header.startswith("common/gpu/")):
        why.append("common/net/ uses no Vulkan or GLFW (that is common/gpu)")
    return why


def check_tree(root):
    """(number of files checked, list of 'FILE:LINE: ...' findings)."""
    findings = []
    checked = 0
    for top in ("common", "display", "head"):
        base = os.path.join(root, top)
        for directory, dirs, files in os.walk(base):
            dirs.sort()
            for name in sorted(files):
                if not name.endswith(SOURCE_EXTENSIONS):
                    continue
                full = os.path.join(directory, name)
                rel = os.path.relpath(full, root).replace(os.sep, "/")
                part = part_of(rel)
                checked += 1
                with open(full, encoding="utf-8", errors="replace") as f:
                    for number, line in enumerate(f, 1):
                        if part == "head" and not line.lstrip().startswith("//"):
                            d = RAW_DESTROY.search(line)
                            if d:
                                findings.append(f"{rel}:{number}: {d.group(0).rstrip('( ')}: head/ calls no raw "
                                                "Vulkan destroy (use the owners of common/gpu)")
                        m = INCLUDE.match(line)
                        if not m:
                            continue
                        header = m.group(2).strip()
                        shown = f"<{header}>" if m.group(1) == "<" else f'"{header}"'
                        for why in violations(part, header):
                            findings.append(f"{rel}:{number}: #include {shown}: {why}")
    return checked, findings


def self_test():
    """Each rule, broken once in a temporary tree, must be reported with its file and line."""
    plants = {
        "head/gui/bad.cpp": '#include "display/raycaster.hpp"\n',
        "head/wall/bad.hpp": '#pragma once\n\n#include "display/vk/device.hpp"\n',
        "display/bad.cpp": '#include "head/wall/session.hpp"\n',
        "common/bad_vulkan.hpp": "#include <vulkan/vulkan.h>\n",
        "common/bad_glfw.cpp": "#include <GLFW/glfw3.h>\n",
        "common/bad_zmq.cpp": "#include <zmq.hpp>\n",
        "common/bad_zmq_c.cpp": "#include <zmq.h>\n",
        "common/bad_zmq_addon.cpp": "#include <zmq_addon.hpp>\n",
        "common/bad_gpu.cpp": '#include "common/gpu/device.hpp"\n',
        "common/bad_net.cpp": '#include "common/net/curve.hpp"\n',
        "common/gpu/bad_display.cpp": '#include "display/raycaster.hpp"\n',
        "common/gpu/bad_head.cpp": '  #  include "head/gui/gui_app.hpp"\n',
        "common/gpu/bad_zmq.cpp": "#include <zmq.hpp>\n",
        "common/net/bad_vulkan.cpp": "#include <vulkan/vulkan.h>\n",
        "head/gui/bad_destroy.cpp": "void f() {\n  vkDestroyFramebuffer(d, fb, nullptr);\n}\n",
    }
    allowed = {
        "head/gui/good.cpp": '#include "common/gpu/swapchain.hpp"\n#include <vulkan/vulkan.h>\n'
                             "#include <GLFW/glfw3.h>\n",
        "display/good.cpp": '#include "common/gpu/device.hpp"\n#include "common/net/curve.hpp"\n#include <zmq.hpp>\n',
        "common/good.cpp": '#include "common/result.hpp"\n// #include in a comment: "display/x.hpp"\n',
        "head/gui/good_owner.cpp": "// no vkDestroyImage(...) here: the owner does it\nvk::Image image;\n",
        "common/gpu/good_destroy.cpp": "void f() { vkDestroyImage(d, i, nullptr); }\n",
        "common/gpu/good.cpp": "#include <vulkan/vulkan.h>\n#include <GLFW/glfw3.h>\n",
        "common/net/good.cpp": "#include <zmq.hpp>\n",
    }
    with tempfile.TemporaryDirectory() as root:
        for rel, text in {**plants, **allowed}.items():
            os.makedirs(os.path.dirname(os.path.join(root, rel)), exist_ok=True)
            with open(os.path.join(root, rel), "w") as f:
                f.write(text)
        _, findings = check_tree(root)
    failures = []
    for rel, text in plants.items():
        first = text.index("include") if "#" in text else text.index("vk")
        line = text[:first].count("\n") + 1
        if not any(f.startswith(f"{rel}:{line}:") for f in findings):
            failures.append(f"planted include not reported: {rel}:{line}")
    for rel in allowed:
        failures += [f"allowed include reported: {f}" for f in findings if f.startswith(rel + ":")]
    for f in failures:
        print("arch.includes self-test: FAIL: " + f)
    if not failures:
        print(f"arch.includes self-test: every one of {len(plants)} planted breaks reported, "
              f"none of the allowed ones")
    return 1 if failures else 0


def main(argv):
    if len(argv) > 1 and argv[1] == "--self-test":
        return self_test()
    root = argv[1] if len(argv) > 1 else os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
    root = os.path.abspath(root)
    checked, findings = check_tree(root)
    if checked == 0:
        print(f"arch.includes: FAIL: no source files under {root}/common, display, head")
        return 1
    for f in findings:
        print(f)
    if findings:
        print(f"arch.includes: FAIL: {len(findings)} break(s) of the parts' rules "
              f"({checked} files checked, rules in docs/architecture.md)")
        return 1
    print(f"arch.includes: {checked} files of common/, display/ and head/ keep the parts' rules")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
