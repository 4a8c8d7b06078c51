"""Run Cortex-M code on the host: Unicorn (Thumb, M-profile) + capstone + pyelftools.

Bare-metal harness, no vector table: the ELF's loadable segments are copied into mapped
flash and RAM, SP is set, arguments go in r0..r3 (AAPCS), LR holds a sentinel return
address, and the emulation stops when the function returns to it.  Only instructions of
the call are traced.

Counting: Unicorn's code hook sees every executed instruction except those whose
condition fails inside an IT block; those are recovered from the gap they leave (the
next traced PC lies beyond them), so the trace holds every *issued* instruction, each
marked executed or not, and every PC-writing instruction marked taken or not by the
next PC.  ``timing_model.price`` turns the trace into estimated cycles (model).
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

try:  # the tools are optional extras ("bench"); the caller reports their absence
    import capstone
    from capstone import arm_const as cs_arm
    from elftools.elf.elffile import ELFFile
    from elftools.elf.sections import SymbolTableSection
    import unicorn
    from unicorn import arm_const as uc_arm
except ImportError as exc:  # pragma: no cover - exercised by the missing-tool policy
    IMPORT_ERROR = exc
else:
    IMPORT_ERROR = None

from . import timing_model as tm

FLASH_BASE = 0x0800_0000
FLASH_SIZE = 0x0010_0000          # 1 MiB
RAM_BASE = 0x2000_0000
RAM_SIZE = 0x0004_0000            # 256 KiB
HEAP_BASE = RAM_BASE + 0x0001_0000
STACK_TOP = RAM_BASE + RAM_SIZE
SENTINEL = FLASH_BASE + FLASH_SIZE - 0x10   # inside the flash mapping, never code
MAX_INSNS = 5_000_000

CPU_MODELS = {}
if IMPORT_ERROR is None:
    # Unicorn has no Cortex-M0+ model; its Cortex-M0 runs the same ARMv6-M code (it also runs
    # ARMv7-M instructions: timing_model.price_v6m rejects those in an M0+ trace).
    CPU_MODELS = {"cortex-m3": uc_arm.UC_CPU_ARM_CORTEX_M3, "cortex-m4": uc_arm.UC_CPU_ARM_CORTEX_M4,
                  "cortex-m0plus": uc_arm.UC_CPU_ARM_CORTEX_M0}


def require_tools() -> None:
    if IMPORT_ERROR is not None:
        raise RuntimeError(f"benchmark tools missing ({IMPORT_ERROR}): pip install -e '.[bench]'")


@dataclass
class CallResult:
    ret: int
    cost: tm.Cost
    trace_len: int

    @property
    def instructions(self) -> int:
        return self.cost.instructions


class Machine:
    """One ELF image in one emulated core."""

    def __init__(self, elf_path: Path, core: str):
        require_tools()
        self.core = core
        self.elf_path = Path(elf_path)
        self.uc = unicorn.Uc(unicorn.UC_ARCH_ARM, unicorn.UC_MODE_THUMB | unicorn.UC_MODE_MCLASS)
        self.uc.ctl_set_cpu_model(CPU_MODELS[core])
        self.uc.mem_map(FLASH_BASE, FLASH_SIZE)
        self.uc.mem_map(RAM_BASE, RAM_SIZE)
        self.symbols: dict[str, tuple[int, int, str]] = {}   # name -> (address, size, type)
        self.insns: dict[int, tm.Insn] = {}
        self._load()
        self._heap = HEAP_BASE
        self._trace: list[int] = []
        self.last_trace: list[int] = []
        self.uc.hook_add(unicorn.UC_HOOK_CODE, self._hook, begin=FLASH_BASE,
                         end=FLASH_BASE + FLASH_SIZE - 1)

    # -- loading -------------------------------------------------------------------
    def _load(self) -> None:
        with open(self.elf_path, "rb") as fh:
            elf = ELFFile(fh)
            for seg in elf.iter_segments():
                if seg["p_type"] != "PT_LOAD" or seg["p_memsz"] == 0:
                    continue
                data = seg.data()
                self.uc.mem_write(seg["p_paddr"], data)
                if seg["p_vaddr"] != seg["p_paddr"]:
                    self.uc.mem_write(seg["p_vaddr"], data)
                pad = seg["p_memsz"] - seg["p_filesz"]
                if pad:
                    self.uc.mem_write(seg["p_vaddr"] + seg["p_filesz"], b"\0" * pad)
            functions = []   # every function symbol: static helpers of one name may exist once per file
            for sec in elf.iter_sections():
                if isinstance(sec, SymbolTableSection):
                    for sym in sec.iter_symbols():
                        kind = sym["st_info"]["type"]
                        if kind in ("STT_FUNC", "STT_OBJECT") and sym.name:
                            addr = sym["st_value"] & ~1 if kind == "STT_FUNC" else sym["st_value"]
                            self.symbols[sym.name] = (addr, sym["st_size"], kind)
                            if kind == "STT_FUNC":
                                functions.append((addr, sym["st_size"]))
        md = capstone.Cs(capstone.CS_ARCH_ARM, capstone.CS_MODE_THUMB | capstone.CS_MODE_MCLASS)
        md.detail = True
        for addr, size in functions:
            if size == 0 or addr in self.insns:
                continue
            code = bytes(self.uc.mem_read(addr, size))
            off = 0
            while off < size:  # literal pools stop the decoder: skip a halfword, go on
                decoded = False
                for ci in md.disasm(code[off:], addr + off):
                    self.insns.setdefault(ci.address, _static(ci))
                    off = ci.address + ci.size - addr
                    decoded = True
                if not decoded:
                    off += 2

    # -- memory helpers ------------------------------------------------------------
    def alloc(self, nbytes: int, align: int = 8) -> int:
        self._heap = (self._heap + align - 1) & ~(align - 1)
        addr = self._heap
        self._heap += max(nbytes, 1)
        if self._heap > STACK_TOP - 0x4000:
            raise MemoryError("emulator heap exhausted")
        self.uc.mem_write(addr, b"\0" * max(nbytes, 1))
        return addr

    def reset_heap(self) -> None:
        self._heap = HEAP_BASE

    def write_i16(self, addr: int, values) -> None:
        self.uc.mem_write(addr, np.asarray(values, dtype="<i2").tobytes())

    def read_i16(self, addr: int, n: int) -> np.ndarray:
        return np.frombuffer(bytes(self.uc.mem_read(addr, 2 * n)), dtype="<i2").copy()

    def write_i32(self, addr: int, values) -> None:
        self.uc.mem_write(addr, np.asarray(values, dtype="<i4").tobytes())

    def read_i32(self, addr: int, n: int) -> np.ndarray:
        return np.frombuffer(bytes(self.uc.mem_read(addr, 4 * n)), dtype="<i4").copy()

    def array_i32(self, values) -> int:
        values = np.asarray(values, dtype=np.int32)
        addr = self.alloc(4 * len(values), 8)
        self.write_i32(addr, values)
        return addr

    def read_u32(self, addr: int) -> int:
        return int.from_bytes(bytes(self.uc.mem_read(addr, 4)), "little")

    def array_i16(self, values) -> int:
        values = np.asarray(values, dtype=np.int16)
        addr = self.alloc(2 * len(values), 8)
        self.write_i16(addr, values)
        return addr

    def address(self, name: str) -> int:
        if name not in self.symbols:
            raise KeyError(f"{name} not in {self.elf_path.name}")
        return self.symbols[name][0]

    def has(self, name: str) -> bool:
        return name in self.symbols

    # -- calling -------------------------------------------------------------------
    def _hook(self, uc, address, size, user_data):
        self._trace.append(address)

    def call(self, func: str | int, *args: int, count: bool = True) -> CallResult:
        """Call `func(*args)` (ints, AAPCS: r0..r3, the rest on the stack) and price the
        call on this core."""
        entry = self.address(func) if isinstance(func, str) else func
        regs = (uc_arm.UC_ARM_REG_R0, uc_arm.UC_ARM_REG_R1, uc_arm.UC_ARM_REG_R2, uc_arm.UC_ARM_REG_R3)
        for reg, value in zip(regs, args):
            self.uc.reg_write(reg, int(value) & 0xFFFFFFFF)
        stacked = args[4:]
        sp = STACK_TOP - 8 * ((len(stacked) + 1) // 2)       # 8-byte aligned at the call
        for i, value in enumerate(stacked):
            self.uc.mem_write(sp + 4 * i, (int(value) & 0xFFFFFFFF).to_bytes(4, "little"))
        self.uc.reg_write(uc_arm.UC_ARM_REG_SP, sp)
        self.uc.reg_write(uc_arm.UC_ARM_REG_LR, SENTINEL | 1)
        self._trace = []
        self.uc.emu_start(entry | 1, SENTINEL, count=MAX_INSNS)
        if self.uc.reg_read(uc_arm.UC_ARM_REG_PC) & ~1 != SENTINEL:
            raise RuntimeError(f"{func} did not return within {MAX_INSNS} instructions")
        ret = self.uc.reg_read(uc_arm.UC_ARM_REG_R0)
        trace = self.last_trace = self._trace     # kept for profile.py
        if not count:
            return CallResult(ret, tm.Cost(), len(trace))
        events = self.events(trace)
        cost = tm.price(self.core, events, include_call=self.insns.get(entry))
        return CallResult(ret, cost, len(trace))

    def events(self, trace: list[int]) -> list[tm.Event]:
        """Executed PCs -> issued instructions (condition-failed IT ones restored)."""
        out = []
        insns = self.insns
        n = len(trace)
        for i, pc in enumerate(trace):
            insn = insns.get(pc)
            if insn is None:
                raise RuntimeError(f"executed {pc:#x}, not inside any decoded function")
            nxt = trace[i + 1] if i + 1 < n else SENTINEL
            fall = pc + insn.size
            if insn.writes_pc or insn.name in tm.BRANCH_DIRECT or insn.name in tm.TABLE_BRANCH:
                taken = nxt != fall
                out.append(tm.Event(insn, True, taken, insns.get(nxt) if taken else None))
                continue
            out.append(tm.Event(insn, True))
            addr = fall
            while addr != nxt:  # skipped: condition failed inside an IT block
                skipped = insns.get(addr)
                if skipped is None or not skipped.conditional:
                    raise RuntimeError(f"unexplained gap in the trace: {pc:#x} -> {nxt:#x}")
                out.append(tm.Event(skipped, False))
                addr += skipped.size
                if addr > nxt:
                    raise RuntimeError(f"trace gap misaligned: {pc:#x} -> {nxt:#x}")
        return out


def _static(ci) -> tm.Insn:
    """capstone instruction -> timing_model.Insn."""
    name = ci.insn_name()
    reads, writes = ci.regs_access()
    rd = frozenset(ci.reg_name(r) for r in reads)
    wr = frozenset(ci.reg_name(r) for r in writes)
    addr_regs = set()
    nregs = 0
    ops = ci.operands
    for op in ops:
        if op.type == cs_arm.ARM_OP_MEM:
            if op.mem.base:
                addr_regs.add(ci.reg_name(op.mem.base))
            if op.mem.index:
                addr_regs.add(ci.reg_name(op.mem.index))
    if name in tm.LOAD_MULTIPLE or name in tm.STORE_MULTIPLE:
        if name in ("push", "pop"):
            addr_regs.add("sp")
            nregs = len(ops)
        else:
            addr_regs.add(ci.reg_name(ops[0].reg))
            nregs = len(ops) - 1
    writes_pc = "pc" in wr
    if name in ("pop", "ldm", "ldmdb"):
        writes_pc = any(op.type == cs_arm.ARM_OP_REG and ci.reg_name(op.reg) == "pc" for op in ops)
    if name in tm.LOAD_SINGLE and ops and ops[0].type == cs_arm.ARM_OP_REG:
        writes_pc = ci.reg_name(ops[0].reg) == "pc"
    if writes_pc:
        wr = wr | {"pc"}
    return tm.Insn(
        address=ci.address, size=ci.size, name=name, text=f"{ci.mnemonic} {ci.op_str}".strip(),
        conditional=ci.cc not in (cs_arm.ARM_CC_AL, cs_arm.ARM_CC_INVALID) and name != "it",
        reads=rd, writes=wr - {"itstate"}, addr_regs=frozenset(addr_regs),
        writeback=bool(ci.writeback), nregs=nregs, writes_pc=writes_pc,
    )
