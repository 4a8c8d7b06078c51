"""Cross-build a generated library, CMSIS-DSP and the harness with arm-none-eabi-gcc.

One image per (core, optimisation): every object linked without garbage collection into
``<cache>/bench/<library>/<config>/bench.elf`` (what the emulator runs), plus, for code size, one
garbage-collected link per function set (``closure``): the bytes a firmware needs for
that work, helpers and tables included.  Builds are cached by a hash of every input.
"""
from __future__ import annotations

import hashlib
import json
import shutil
import subprocess
from dataclasses import dataclass, field
from pathlib import Path

from . import cmsis_source

from compassgen.paths import cache_dir

# The harness ships with the package (package data).
BENCH = Path(__file__).resolve().parent
HARNESS = BENCH / "harness"
OUR_INCLUDE = BENCH / "include"
CC = "arm-none-eabi-gcc"

# The Cortex-M0+ (ARMv6-M: no divide, 32x32->32 multiply, no DSP): the same sources built
# with -mcpu=cortex-m0plus (CMSIS-DSP's ARM_MATH_CM0_FAMILY path, libgcc/newlib's v6-m
# multilib), run on Unicorn's Cortex-M0 and priced by timing_model's V rules.
CORES = ("cortex-m3", "cortex-m4", "cortex-m0plus")
OPTS = ("-O2", "-Os")
SHORT = {"cortex-m3": "M3", "cortex-m4": "M4", "cortex-m0plus": "M0+"}

# The same flags for every C file of every library (the issue: same compiler and flags).
# Soft float, Thumb-2, one section per function/object (for the size closures), and
# CMSIS-DSP's loop unrolling on.
COMMON_FLAGS = ["-mthumb", "-mfloat-abi=soft", "-std=c99", "-ffunction-sections",
                "-fdata-sections", "-fno-common", "-DARM_MATH_LOOPUNROLL"]
# newlib functions the code may call (GCC turns copy loops into memmove calls, CMSIS-DSP's
# init functions call memset): linked from newlib's libc.a like in any firmware, executed
# and counted when called, but left out of the code-size figures (listed separately).
LIBC_FUNCS = ("memset", "memcpy", "memmove")
LIBS = ["-Wl,--start-group", "-lc", "-lgcc", "-Wl,--end-group"]


@dataclass(frozen=True)
class Config:
    core: str
    opt: str

    @property
    def name(self) -> str:
        return f"{SHORT[self.core]}{self.opt}"

    @property
    def flags(self) -> list[str]:
        return [f"-mcpu={self.core}", *COMMON_FLAGS, self.opt]


CONFIGS = [Config(c, o) for c in CORES for o in OPTS]


@dataclass
class Image:
    config: Config
    directory: Path
    elf: Path
    objects: dict = field(default_factory=dict)   # group -> [Path]

    def closure(self, roots: list[str], groups: list[str]) -> dict:
        """Bytes per output section of a --gc-sections link kept alive by `roots`."""
        key = hashlib.sha256(("|".join(roots) + "#" + "|".join(groups)).encode()).hexdigest()[:12]
        out = self.directory / "closure" / f"{roots[0]}-{key}.elf"
        objs = [o for g in groups for o in self.objects[g]]
        if not out.exists() or any(o.stat().st_mtime > out.stat().st_mtime for o in objs):
            out.parent.mkdir(parents=True, exist_ok=True)
            cmd = [CC, *self.config.flags, "-nostdlib", "-T", str(HARNESS / "bench.ld"),
                   "-Wl,--gc-sections", f"-Wl,-e,{roots[0]}",
                   *[f"-Wl,-u,{r}" for r in roots], *map(str, objs), *LIBS, "-o", str(out)]
            _run(cmd)
        return section_sizes(out, exclude=LIBC_FUNCS)

    def libc_calls(self, roots: list[str], groups: list[str]) -> list[str]:
        """libc functions the closure of `roots` pulls in (excluded from its sizes)."""
        self.closure(roots, groups)
        key = hashlib.sha256(("|".join(roots) + "#" + "|".join(groups)).encode()).hexdigest()[:12]
        out = self.directory / "closure" / f"{roots[0]}-{key}.elf"
        return sorted(n for n in func_symbols(out) if n in LIBC_FUNCS)


def section_sizes(elf_path: Path, exclude=()) -> dict:
    from elftools.elf.elffile import ELFFile
    from elftools.elf.sections import SymbolTableSection

    sizes = {"text": 0, "rodata": 0, "data": 0, "bss": 0}
    with open(elf_path, "rb") as fh:
        elf = ELFFile(fh)
        for sec in elf.iter_sections():
            key = sec.name.lstrip(".")
            if key in sizes:
                sizes[key] += sec["sh_size"]
        for sec in elf.iter_sections():
            if isinstance(sec, SymbolTableSection):
                for sym in sec.iter_symbols():
                    if sym.name in exclude and sym["st_info"]["type"] == "STT_FUNC":
                        sizes["text"] -= sym["st_size"]
    return sizes


def func_symbols(elf_path: Path) -> set:
    from elftools.elf.elffile import ELFFile
    from elftools.elf.sections import SymbolTableSection

    names = set()
    with open(elf_path, "rb") as fh:
        for sec in ELFFile(fh).iter_sections():
            if isinstance(sec, SymbolTableSection):
                names |= {s.name for s in sec.iter_symbols() if s["st_info"]["type"] == "STT_FUNC"}
    return names


def compiler_version() -> str:
    return subprocess.run([CC, "--version"], capture_output=True, text=True).stdout.splitlines()[0]


def have_compiler() -> bool:
    if shutil.which(CC) is None:
        return False
    probe = subprocess.run([CC, "-mcpu=cortex-m3", "-mthumb", "-x", "c", "-c", "-", "-o", "/dev/null"],
                           input="#include <stdint.h>\nint32_t lcb_probe;\n", capture_output=True, text=True)
    return probe.returncode == 0


def _run(cmd: list[str]) -> None:
    proc = subprocess.run(cmd, capture_output=True, text=True)
    if proc.returncode != 0:
        raise RuntimeError("command failed:\n" + " ".join(cmd) + "\n" + proc.stdout + proc.stderr)


def our_sources(manifest: dict, library_dir: Path) -> list[Path]:
    return [Path(library_dir) / rel for rel in manifest["sources"]]


def glue_source(manifest: dict, directory: Path) -> Path:
    """Generated from manifest.json: sizeof of every kernel's state type (RAM bytes)."""
    lines = ["/* generated by benchmarks/build.py from libcompass/manifest.json */",
             "#include <stdint.h>"]
    for entry in manifest["kernels"].values():
        lines.append(f'#include "{entry["c"]["header"]}"')
    for name, entry in manifest["kernels"].items():
        st = entry["c"].get("state_type")
        if st:
            lines.append(f"const uint32_t lcb_sizeof_{name} = (uint32_t)sizeof({st});")
    path = directory / "ours_glue.c"
    text = "\n".join(lines) + "\n"
    if not path.exists() or path.read_text() != text:
        path.write_text(text)
    return path


def build_dir(library_dir: Path) -> Path:
    """The cache folder of one library's images (one per library, so two don't evict each other)."""
    tag = hashlib.sha256(str(Path(library_dir).resolve()).encode()).hexdigest()[:12]
    return cache_dir("bench", tag)


def build_image(config: Config, manifest: dict, library_dir: Path, cmsis_root: Path, log=None) -> Image:
    library_dir = Path(library_dir)
    directory = build_dir(library_dir) / config.name
    directory.mkdir(parents=True, exist_ok=True)
    glue = glue_source(manifest, directory)
    cmsis_inc = [f"-I{OUR_INCLUDE}", f"-I{cmsis_root / 'Include'}", f"-I{cmsis_root / 'PrivateInclude'}"]
    ours_inc = [f"-I{library_dir / 'include'}"]
    groups = {
        "ours": [(p, ours_inc, []) for p in our_sources(manifest, library_dir)],
        "cmsis": [(cmsis_root / s, cmsis_inc, []) for s in cmsis_source.SOURCES],
        "glue": [(glue, ours_inc, []), (HARNESS / "cmsis_glue.c", cmsis_inc, [])],
    }
    # cache key: compiler, flags, every input file
    h = hashlib.sha256(compiler_version().encode() + " ".join(config.flags).encode())
    for items in groups.values():
        for src, inc, extra in items:
            h.update(str(src).encode() + b"\0" + src.read_bytes() + " ".join(inc + extra).encode())
    for hdr in sorted((library_dir / "include").glob("*.h")) + sorted(OUR_INCLUDE.glob("*.h")) + \
            [HARNESS / "bench.ld"]:
        h.update(hdr.read_bytes())
    stamp = h.hexdigest()
    image = Image(config, directory, directory / "bench.elf")
    for group, items in groups.items():
        image.objects[group] = [directory / "obj" / group / (src.stem + ".o") for src, _, _ in items]
    stamp_file = directory / "stamp.json"
    if stamp_file.exists() and image.elf.exists():
        if json.loads(stamp_file.read_text()).get("stamp") == stamp:
            return image
    if directory.joinpath("closure").exists():
        shutil.rmtree(directory / "closure")
    for group, items in groups.items():
        (directory / "obj" / group).mkdir(parents=True, exist_ok=True)
        for (src, inc, extra), obj in zip(items, image.objects[group]):
            if log:
                log(f"  cc {config.name} {src.name}")
            _run([CC, *config.flags, *inc, *extra, "-c", str(src), "-o", str(obj)])
    all_objs = [o for objs in image.objects.values() for o in objs]
    _run([CC, *config.flags, "-nostdlib", "-T", str(HARNESS / "bench.ld"), "-Wl,-e,0",
          *map(str, all_objs), "-Wl,--undefined=memset", "-Wl,--undefined=memcpy",
          "-Wl,--undefined=memmove", *LIBS, "-o", str(image.elf)])
    dis = subprocess.run(["arm-none-eabi-objdump", "-d", str(image.elf)], capture_output=True, text=True)
    (directory / "bench.dis").write_text(dis.stdout)
    stamp_file.write_text(json.dumps({"stamp": stamp, "flags": config.flags}))
    return image
