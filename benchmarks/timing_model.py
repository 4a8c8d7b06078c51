"""The cycle model: estimated cycles (model) for Cortex-M3, Cortex-M4 and Cortex-M0+, zero wait states.

Every figure this module produces is an *estimate from this model*, never a measurement:
label it "estimated cycles (model)".  Instruction counts come from the emulator and are
exact; this module only prices them.

Sources (the ARM Technical Reference Manuals, zero-wait-state memory, no interrupts):

* [M3] Cortex-M3 TRM, ARM DDI 0337 (r1p1 "Table 18-1 Instruction timings"; r2p0/r2p1
  section 3.3 "Instruction set summary" and 3.3.1 "Load/store timings").
* [M4] Cortex-M4 TRM, ARM DDI 0439 (section 3.3 "Instruction set summary", Table 3-1,
  and 3.3.2 "Load/store timings").
* [M0+] Cortex-M0+ TRM, ARM DDI 0484C (section 3.3 "Instruction set summary", Table 3.1
  "Cortex-M0+ instruction summary"); its cores are priced by rules V1..V7 below.

The rules, each with its basis (``RULES`` below repeats them for the README):

R1  Data processing (ALU, shifts, bit-field, extend, CLZ, SSAT/USAT, MOVW/MOVT, ...): 1.
    [M3] Table 18-1 / [M4] Table 3-1.  If it writes the PC (MOV pc / ADD pc): 1 + P.
R2  MUL: 1 on both cores.  MLA, MLS: 2 on M3, 1 on M4.  [M3], [M4] "Multiply".
R3  SMULL/UMULL: 3..5 on M3, 1 on M4; SMLAL/UMLAL: 4..7 on M3, 1 on M4.  The M3 ends
    these early depending on the operand values ([M3]: "early termination depending on
    the size of source values"); the exact rule is not published, so the model keeps the
    range: ``hi`` takes the worst case, ``lo`` the best case.
R4  SDIV/UDIV: 2..12 on both cores, early termination, range kept as in R3.
R5  DSP-extension instructions (SMLAD, SMLALD, SMUAD, SMULBB..., QADD16, PKHBT, SXTB16, ...):
    1 on M4 ([M4] Table 3-1); they do not exist on the M3 (ARMv7-M), so meeting one in an
    M3 trace is an error.
R6  Single loads (LDR, LDRH, LDRB, LDRSH, LDRSB, LDREX): 2.  A load that directly follows
    a single load, and whose address registers (base, index) are not written by that
    previous load, is pipelined with it and costs 1: N back-to-back loads cost N + 1.
    [M3] 3.3.1 / [M4] 3.3.2: "LDR [any] are pipelined when possible ... one cycle is
    removed from the cost of the next instruction"; "LDR R0,[R1,R5]; LDR R1,[R2];
    LDR R2,[R3,#4] - normally four cycles total".  Nothing pipelines after a store, nor
    after LDRD/LDM.  A load with base update (writeback) is "not normally pipelined": it
    costs 2 even after a load (the TRM's "reduced to one cycle if the next instruction
    reads no register" refinement is not modelled; it would only lower figures).
R7  Single stores (STR, STRH, STRB, STREX): 1.  [M3]/[M4]: "STR Rx,[Ry,#imm] is always
    one cycle" (write buffer).
R8  Address-generation stall: a load or store whose address registers are written by the
    immediately preceding data-processing or multiply instruction costs 1 more.
    [M3]/[M4]: "Any load or store that generates an address dependent on the result of a
    preceding data processing operation will stall the pipeline for an additional cycle".
R9  LDRD/STRD: 1 + N with N = 2, i.e. 3; never pipelined ([M3]/[M4]: "LDRD and STRD
    cannot be pipelined with preceding or following instructions ... three cycles").
R10 LDM/STM/PUSH/POP: 1 + N for N registers; + P when the PC is loaded.
R11 LDR to the PC: 2 + P with P = 3 ([M3]/[M4]: "LDR PC,[any] ... two cycles for the load,
    and three cycles for the pipeline reload").  POP/LDM loading the PC also use P = 3.
R12 Branches B, B<cond>, BL, CBZ, CBNZ, BX, BLX: taken 1 + P, not taken 1 (a taken branch
    is recognised by the next executed PC).  P is "1 to 3 depending on the alignment and
    width of the target instruction, and whether the processor manages to speculate the
    address early" ([M4] Table 3-1 note; [M3] Table 18-1 note).  The model fixes it:
    P = 1 for a direct branch (target known at decode), P = 2 for a branch whose target
    comes from a register (BX, BLX, MOV/ADD pc), + 1 when the target instruction is a
    32-bit instruction at a halfword (not word) aligned address, at most 3.
R13 TBB/TBH: 2 (load) + 1 (add) + 3 (reload) = 6 ([M3]/[M4] load/store timings).
R14 IT: 1 (the TRM's folding of IT onto a preceding 16-bit instruction, 0 cycles, is not
    modelled).  An instruction whose condition fails inside an IT block: 1, whatever it is
    (it is issued and does nothing); it counts as an executed instruction.
R15 The call itself: every measured call adds one BL to the function (1 instruction,
    1 + P cycles by R12), as the caller's BL would.

Not modelled (documented, same for every kernel): wait states, bus contention of
literal loads ("LDR Rx,[PC,#imm] might add a cycle"), unaligned accesses, interrupts,
the write buffer filling.

The Cortex-M0+ (ARMv6-M, two-stage pipeline) is priced from [M0+] Table 3.1 alone, which
gives one figure per instruction and no pipelining or stall rule:

V1  Data processing (MOVS/MOV, ADDS/ADD, ADCS, SUBS, SBCS, RSBS, CMP, CMN, ANDS, EORS, ORRS,
    BICS, MVNS, TST, the shifts and RORS, ADR, SP adjustments, SXTB/SXTH/UXTB/UXTH, REV*):
    1; MOV or ADD writing the PC: 2.
V2  MULS: "1 or 32", an implementation option (fast or small multiplier).  The model takes
    the fast one (1 cycle, e.g. NXP's LPC800 manual lists MULS at 1); on a part built with
    the small multiplier add 31 cycles per MULS (by_rule["V2"] counts them).
V3  Single loads and stores, every addressing mode (LDR, LDRH, LDRB, LDRSH, LDRSB, STR,
    STRH, STRB; literal and SP-relative included): 2.  The table's "or 1" is the
    single-cycle I/O port, which no kernel touches.
V4  LDM, STM, PUSH, POP: 1 + N; POP loading the PC: 3 + N (N = registers in the list,
    the PC included, as R10 counts them).
V5  B<cond>: 2 taken, 1 not taken; B: 2; BL: 3; BX, BLX: 2.  No alignment term: the table
    gives none.
V6  MRS, MSR, DMB, DSB, ISB: 3 (in no kernel; listed so that a trace holding one is priced).
V7  The call itself: the caller's BL (1 instruction, 3 cycles by V5).

An instruction outside ARMv6-M (Thumb-2 wide data processing, IT, CBZ, UDIV, MLA, SMULL,
LDRD, ...) in a Cortex-M0+ trace is an error.  This check matters: Unicorn's Cortex-M0
CPU model, which the benchmark runs ARMv6-M code on, executes such instructions (a UDIV
ran on it), so the model is what guarantees that a priced M0+ trace is ARMv6-M code.
"""
from __future__ import annotations

from dataclasses import dataclass, field

CORES = ("cortex-m3", "cortex-m4", "cortex-m0plus")
V6M_CORES = ("cortex-m0plus",)      # priced by the V rules (ARMv6-M)

RULES = {
    "R1": "data processing 1; writing the PC 1+P",
    "R2": "MUL 1; MLA/MLS 2 on M3, 1 on M4",
    "R3": "SMULL/UMULL 3..5 on M3 (1 on M4); SMLAL/UMLAL 4..7 on M3 (1 on M4); range kept (lo/hi)",
    "R4": "SDIV/UDIV 2..12; range kept (lo/hi)",
    "R5": "DSP extension (SMLAD, SMLALD, PKHBT, QADD16, ...) 1 on M4, not on M3",
    "R6": "single load 2; 1 when pipelined after a single load whose result is not its address; base-update loads 2",
    "R7": "single store 1",
    "R8": "+1 when a load/store address register was written by the previous data-processing/multiply instruction",
    "R9": "LDRD/STRD 3, never pipelined",
    "R10": "LDM/STM/PUSH/POP 1+N (+P=3 when loading PC)",
    "R11": "LDR to PC 2+P, P=3",
    "R12": "branch taken 1+P, not taken 1; P=1 direct, 2 register target, +1 if target is a wide instruction at a halfword address, max 3",
    "R13": "TBB/TBH 6",
    "R14": "IT 1; condition-failed instruction in an IT block 1",
    "R15": "each call adds the caller's BL (1 instruction, 1+P cycles)",
}

RULES_V6M = {
    "V1": "data processing 1; MOV/ADD writing the PC 2",
    "V2": "MULS 1 (fast-multiplier option; 32 with the small multiplier)",
    "V3": "single load or store 2 (1 only to the single-cycle I/O port)",
    "V4": "LDM/STM/PUSH/POP 1+N; POP with PC 3+N (N counts PC)",
    "V5": "B<cond> taken 2, not taken 1; B 2; BL 3; BX/BLX 2",
    "V6": "MRS/MSR/DMB/DSB/ISB 3",
    "V7": "each call adds the caller's BL (1 instruction, 3 cycles)",
}

# --- instruction classes, by capstone's canonical instruction name (insn_name()) -------

DATA_PROCESSING = frozenset("""
adc adcs add adds addw adr and ands asr asrs bic bics bfc bfi clz cmn cmp eor eors lsl lsls
lsr lsrs mov movs movw movt mvn mvns neg negs orn orr orrs rbit rev rev16 revsh ror rors rrx
rsb rsbs sbc sbcs sbfx ssat sub subs subw sxtb sxth teq tst ubfx usat uxtb uxth nop hint
yield wfi wfe sev dmb dsb isb mrs msr cpsie cpsid bkpt udf
""".split())

# DSP extension (ARMv7E-M only).  Single-cycle on the Cortex-M4 (R5).
DSP_EXTENSION = frozenset("""
pkhbt pkhtb qadd qsub qdadd qdsub qadd16 qadd8 qasx qsax qsub16 qsub8 sadd16 sadd8 sasx ssax
ssub16 ssub8 shadd16 shadd8 shasx shsax shsub16 shsub8 uadd16 uadd8 uasx usax usub16 usub8
uhadd16 uhadd8 uhasx uhsax uhsub16 uhsub8 uqadd16 uqadd8 uqasx uqsax uqsub16 uqsub8 usad8
usada8 sel ssat16 usat16 sxtab sxtab16 sxtah sxtb16 uxtab uxtab16 uxtah uxtb16
smulbb smulbt smultb smultt smulwb smulwt smlabb smlabt smlatb smlatt smlawb smlawt
smlalbb smlalbt smlaltb smlaltt smlad smladx smlsd smlsdx smlald smlaldx smlsld smlsldx
smuad smuadx smusd smusdx smmul smmulr smmla smmlar smmls smmlsr umaal
""".split())

MUL = frozenset({"mul", "muls"})
MLA = frozenset({"mla", "mls"})
LONG_MUL = frozenset({"smull", "umull"})
LONG_MLA = frozenset({"smlal", "umlal"})
DIV = frozenset({"sdiv", "udiv"})

LOAD_SINGLE = frozenset({"ldr", "ldrb", "ldrh", "ldrsb", "ldrsh", "ldrt", "ldrbt", "ldrht",
                         "ldrsbt", "ldrsht", "ldrex", "ldrexb", "ldrexh"})
STORE_SINGLE = frozenset({"str", "strb", "strh", "strt", "strbt", "strht",
                          "strex", "strexb", "strexh"})
LOAD_DUAL = frozenset({"ldrd"})
STORE_DUAL = frozenset({"strd"})
LOAD_MULTIPLE = frozenset({"ldm", "ldmdb", "pop"})
STORE_MULTIPLE = frozenset({"stm", "stmdb", "push"})
BRANCH_DIRECT = frozenset({"b", "bl", "cbz", "cbnz"})
BRANCH_REGISTER = frozenset({"bx", "blx"})
TABLE_BRANCH = frozenset({"tbb", "tbh"})
IT = frozenset({"it"})

MEMORY = LOAD_SINGLE | STORE_SINGLE | LOAD_DUAL | STORE_DUAL | LOAD_MULTIPLE | STORE_MULTIPLE
ALU_LIKE = DATA_PROCESSING | DSP_EXTENSION | MUL | MLA | LONG_MUL | LONG_MLA | DIV

KNOWN = ALU_LIKE | MEMORY | BRANCH_DIRECT | BRANCH_REGISTER | TABLE_BRANCH | IT

# ARMv6-M (Cortex-M0/M0+): the 16-bit Thumb instructions without CBZ/CBNZ/IT, plus BL,
# MRS, MSR and the barriers.  capstone names some with, some without the S suffix.
V6M_DATA = frozenset("""
adc adcs add adds adr and ands asr asrs bic bics cmn cmp eor eors lsl lsls lsr lsrs mov movs
mvn mvns neg negs orr orrs rev rev16 revsh ror rors rsb rsbs sbc sbcs sub subs sxtb sxth tst
uxtb uxth nop yield sev wfe wfi cpsie cpsid bkpt udf svc
""".split())
V6M_MUL = frozenset({"mul", "muls"})
V6M_LOAD_STORE = frozenset({"ldr", "ldrb", "ldrh", "ldrsb", "ldrsh", "str", "strb", "strh"})
V6M_MULTIPLE = frozenset({"ldm", "stm", "push", "pop"})
V6M_BRANCH = frozenset({"b", "bl", "bx", "blx"})
V6M_SPECIAL = frozenset({"mrs", "msr", "dmb", "dsb", "isb"})
V6M_KNOWN = V6M_DATA | V6M_MUL | V6M_LOAD_STORE | V6M_MULTIPLE | V6M_BRANCH | V6M_SPECIAL


@dataclass(frozen=True)
class CoreTable:
    """Cycle figures (lo, hi) per instruction class for one core (R1..R13)."""
    name: str
    mul: tuple = (1, 1)
    mla: tuple = (1, 1)
    long_mul: tuple = (1, 1)
    long_mla: tuple = (1, 1)
    div: tuple = (2, 12)
    has_dsp: bool = True
    load: int = 2
    load_pipelined: int = 1
    store: int = 1
    dual: int = 3
    it: int = 1
    condition_failed: int = 1


TABLES = {
    "cortex-m3": CoreTable("cortex-m3", mul=(1, 1), mla=(2, 2), long_mul=(3, 5), long_mla=(4, 7),
                           div=(2, 12), has_dsp=False),
    "cortex-m4": CoreTable("cortex-m4", mul=(1, 1), mla=(1, 1), long_mul=(1, 1), long_mla=(1, 1),
                           div=(2, 12), has_dsp=True),
}


@dataclass(frozen=True)
class Insn:
    """What the model needs to know of one static instruction (filled from capstone)."""
    address: int
    size: int
    name: str                      # capstone insn_name(): "ldrsh", "b", "it", ...
    text: str = ""                 # mnemonic + operands, for reports
    conditional: bool = False      # has a condition other than AL (B<cond>, or inside IT)
    reads: frozenset = frozenset()
    writes: frozenset = frozenset()
    addr_regs: frozenset = frozenset()   # base/index registers of a memory access
    writeback: bool = False
    nregs: int = 0                 # registers moved by LDM/STM/PUSH/POP
    writes_pc: bool = False

    @property
    def wide(self) -> bool:
        return self.size == 4


@dataclass(frozen=True)
class Event:
    """One issued instruction of a trace."""
    insn: Insn
    executed: bool = True          # False: condition failed inside an IT block
    taken: bool = False            # a PC-writing instruction that changed the flow
    target: Insn | None = None     # the instruction at the branch target (for P)


@dataclass
class Cost:
    instructions: int = 0
    lo: int = 0
    hi: int = 0
    by_rule: dict = field(default_factory=dict)

    def add(self, rule: str, lo: int, hi: int | None = None) -> None:
        hi = lo if hi is None else hi
        self.lo += lo
        self.hi += hi
        a, b = self.by_rule.get(rule, (0, 0))
        self.by_rule[rule] = (a + lo, b + hi)

    def __iadd__(self, other: "Cost") -> "Cost":
        self.instructions += other.instructions
        self.lo += other.lo
        self.hi += other.hi
        for k, (a, b) in other.by_rule.items():
            x, y = self.by_rule.get(k, (0, 0))
            self.by_rule[k] = (x + a, y + b)
        return self


class ModelError(RuntimeError):
    pass


def refill(insn: Insn, target: Insn | None) -> int:
    """P of R11/R12: pipeline refill cycles for a taken branch of `insn` to `target`."""
    if insn.name in LOAD_SINGLE or insn.name in LOAD_MULTIPLE:
        return 3                                       # R11 / R10: load to the PC
    p = 1 if insn.name in BRANCH_DIRECT else 2         # direct vs register target
    if target is not None and target.wide and target.address % 4 == 2:
        p += 1                                         # wide target across a fetch word
    return min(p, 3)


def call_overhead(table: CoreTable, entry: Insn | None) -> Cost:
    """R15: the caller's BL to the function entry."""
    bl = Insn(address=0, size=4, name="bl", text="bl <function> (caller)")
    c = Cost(instructions=1)
    c.add("R15", 1 + refill(bl, entry))
    return c


def price(core: str, events, include_call: Insn | None | bool = False) -> Cost:
    """Price a trace (an iterable of Event) on `core`.  Returns instructions and the
    estimated cycles (model) as a (lo, hi) pair, hi = worst case of the R3/R4 ranges."""
    if core in V6M_CORES:
        return price_v6m(core, events, include_call is not False)
    table = TABLES[core]
    cost = Cost()
    prev: Event | None = None
    for ev in events:
        insn = ev.insn
        name = insn.name
        if name not in KNOWN:
            raise ModelError(f"instruction not in the timing model: {insn.text or name} at {insn.address:#x}")
        if name in DSP_EXTENSION and not table.has_dsp:
            raise ModelError(f"DSP-extension instruction on {core}: {insn.text}")
        cost.instructions += 1
        if not ev.executed:
            cost.add("R14", table.condition_failed)
            prev = ev
            continue
        if name in IT:
            cost.add("R14", table.it)
        elif name in MEMORY:
            stall = _agu_stall(prev, insn)
            if name in LOAD_SINGLE:
                pipelined = (not insn.writeback and prev is not None and prev.executed
                             and prev.insn.name in LOAD_SINGLE and not prev.insn.writes_pc
                             and not (prev.insn.writes & insn.addr_regs))
                if insn.writes_pc:
                    cost.add("R11", table.load + refill(insn, ev.target))
                elif pipelined:
                    cost.add("R6", table.load_pipelined)
                else:
                    cost.add("R6", table.load)
            elif name in STORE_SINGLE:
                cost.add("R7", table.store)
            elif name in LOAD_DUAL or name in STORE_DUAL:
                cost.add("R9", table.dual)
            else:                                          # LDM/STM/PUSH/POP
                n = insn.nregs
                extra = refill(insn, ev.target) if (insn.writes_pc and name in LOAD_MULTIPLE) else 0
                cost.add("R10", 1 + n + extra)
            if stall:
                cost.add("R8", 1)
        elif name in BRANCH_DIRECT or name in BRANCH_REGISTER:
            cost.add("R12", 1 + refill(insn, ev.target) if ev.taken else 1)
        elif name in TABLE_BRANCH:
            cost.add("R13", 6)
        elif name in MUL:
            cost.add("R2", *table.mul)
        elif name in MLA:
            cost.add("R2", *table.mla)
        elif name in LONG_MUL:
            cost.add("R3", *table.long_mul)
        elif name in LONG_MLA:
            cost.add("R3", *table.long_mla)
        elif name in DIV:
            cost.add("R4", *table.div)
        elif name in DSP_EXTENSION:
            cost.add("R5", 1)
        else:                                              # data processing
            if insn.writes_pc and ev.taken:
                cost.add("R1", 1 + refill(insn, ev.target))
            else:
                cost.add("R1", 1)
        prev = ev
    if include_call is not False:
        cost += call_overhead(table, include_call if isinstance(include_call, Insn) else None)
    return cost


def _agu_stall(prev: Event | None, insn: Insn) -> bool:
    """R8: address registers written by the previous data-processing/multiply instruction."""
    if prev is None or not prev.executed:
        return False
    if prev.insn.name not in ALU_LIKE or prev.insn.name in IT:
        return False
    return bool(prev.insn.writes & insn.addr_regs)


def price_v6m(core: str, events, include_call: bool = False) -> Cost:
    """Price a trace on an ARMv6-M core (rules V1..V7): one figure per instruction, so lo = hi."""
    cost = Cost()
    for ev in events:
        insn = ev.insn
        name = insn.name
        if name not in V6M_KNOWN or (insn.wide and name != "bl" and name not in V6M_SPECIAL):
            raise ModelError(f"not an ARMv6-M instruction ({core}): {insn.text or name} at {insn.address:#x}")
        cost.instructions += 1
        if name in V6M_MUL:
            cost.add("V2", 1)
        elif name in V6M_LOAD_STORE:
            cost.add("V3", 2)
        elif name in V6M_MULTIPLE:
            cost.add("V4", (3 if insn.writes_pc else 1) + insn.nregs)
        elif name == "b":
            cost.add("V5", 2 if ev.taken or not insn.conditional else 1)
        elif name == "bl":
            cost.add("V5", 3)
        elif name in V6M_BRANCH:                          # bx, blx
            cost.add("V5", 2)
        elif name in V6M_SPECIAL:
            cost.add("V6", 3)
        else:
            cost.add("V1", 2 if insn.writes_pc else 1)
    if include_call:
        cost.instructions += 1
        cost.add("V7", 3)
    return cost
