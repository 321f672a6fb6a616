"""Fail if a generated function of tests/no-branch contains a conditional jump.

Usage: python3 check_branches.py [--no-calls] <libvsc_no_branch.so>

Disassembles the library once with objdump (x86-64, AT&T syntax), finds each expected
export by its symbol (`<plant>_<scalar>_<function>`, see src/lib.rs), and checks every
instruction of its body, and of every function of the library it calls or tail-jumps
to (recursively), for a conditional branch: `j<cc>` (anything starting with `j` but
`jmp`) or `loop<cc>`. Calls into the math library (sin, cos, pow, ...) and the
integer-power helpers of compiler-builtins are allowed and listed; any other call
target outside the library, an indirect call or jump, or a missing symbol fails.
A canary export with a loop must be found to branch, or the check itself is broken.
Each function may also call sin, cos or sincos at most once per coordinate of its
plant (`TRIG`); with `--no-calls` (a build with vsc's `branch-free-trig`), no function
may call anything. Prints one line per function and `N passed, M failed` last; exit status
1 on failure.
"""

import collections
import re
import subprocess
import sys

PLANTS = ("paper", "wall", "arm3", "chain4")
SCALARS = ("f64", "f32")
FUNCTIONS = (
    "inertia", "bias", "constraint", "jacobian", "jacobian_dot_qdot", "contact_force", "projector",
    "projector_pinv", "reduced_bias", "chart", "transform", "transformed_inertia", "transformed_bias",
    "ns_vsc", "t_vsc", "t_vsc_force_sensitivity", "ctc", "ctc_force_sensitivity",
)
"""Every function the macro generates for a plant with `tangent` (src/lib.rs exports each)."""

TRIG = {"paper": 0, "wall": 2, "arm3": 3, "chain4": 4}
"""The most calls of sin, cos and sincos (f32: sinf, cosf, sincosf) one function of each
plant may make: one sincos per coordinate (the bridge expands sin and cos of sums of
coordinates by the angle-addition formulas, so no other angle is ever evaluated)."""

CANARY = "vsc_no_branch_canary"
"""A loop exported by src/lib.rs: its conditional jump must be found."""

EXPORT = re.compile(r"^(%s)_(%s)_" % ("|".join(PLANTS), "|".join(SCALARS)))

MATH = {
    name + suffix
    for name in ("sin", "cos", "tan", "exp", "log", "pow", "sqrt", "sincos", "exp2", "log2", "fma")
    for suffix in ("", "f")
} | {"__powidf2", "__powisf2"}
"""Calls that are allowed: libm (leaves of the call graph; their own code is not ours)."""

PREFIXES = {"rep", "repz", "repe", "repnz", "repne", "lock", "notrack", "bnd", "data16", "addr32", "cs", "ds"}

HEADER = re.compile(r"^([0-9a-f]+) <(.+)>:$")
INSTRUCTION = re.compile(r"^\s+([0-9a-f]+):\s+(.*)$")
TARGET = re.compile(r"^([0-9a-f]+) <([^>+]+)(\+0x[0-9a-f]+)?>$")
MEMORY_TARGET = re.compile(r"#\s+[0-9a-f]+ <([^>+]+)(\+0x[0-9a-f]+)?>")


def disassemble(library):
    """{symbol: [(address, mnemonic, operands)]} of the library's code sections."""
    text = subprocess.run(
        ["objdump", "-d", "-w", "--no-show-raw-insn", library],
        check=True, capture_output=True, text=True,
    ).stdout
    functions, current = {}, None
    for line in text.splitlines():
        header = HEADER.match(line)
        if header:
            current = functions.setdefault(header.group(2), [])
            continue
        instruction = INSTRUCTION.match(line)
        if instruction and current is not None:
            words = instruction.group(2).split(None, 1)
            while len(words) == 2 and words[0] in PREFIXES:
                words = words[1].split(None, 1)
            mnemonic = words[0] if words else ""
            operands = words[1].strip() if len(words) == 2 else ""
            current.append((int(instruction.group(1), 16), mnemonic, operands))
        elif not line.strip():
            current = None
    return functions


def is_conditional(mnemonic):
    """Whether an x86-64 mnemonic is a conditional branch (`jne`, `jbe,pt`, `loopne`, ...)."""
    base = mnemonic.split(",")[0]
    return (base.startswith("j") and base not in ("jmp", "jmpq", "ljmp")) or base.startswith("loop")


def base_name(symbol):
    """`sin@plt`, `sin@GLIBC_2.2.5` -> `sin`."""
    return symbol.split("@")[0]


GOT_LOAD = re.compile(r"^-?(0x[0-9a-f]+)?\(%rip\),%(\w+)\s+#\s+[0-9a-f]+ <([^>+]+)>$")
REGISTER_CALL = re.compile(r"^\*%(\w+)$")
CALLER_SAVED = {"rax", "rcx", "rdx", "rsi", "rdi", "r8", "r9", "r10", "r11"}
LEGACY = {"a": "rax", "b": "rbx", "c": "rcx", "d": "rdx", "si": "rsi", "di": "rdi", "bp": "rbp", "sp": "rsp"}


def register(name):
    """The 64-bit register a register operand names (`r15d` -> `r15`, `eax` -> `rax`)."""
    numbered = re.match(r"^(r\d+)[dwb]?$", name)
    if numbered:
        return numbered.group(1)
    core = re.sub(r"^[re]", "", name) if len(name) == 3 else name
    core = re.sub(r"[xlh]$", "", core) if core not in LEGACY else core
    return LEGACY.get(core, name)


def check(symbol, functions):
    """(problems, math calls, instructions) of `symbol` and everything it reaches."""
    problems, calls, seen, count = [], collections.Counter(), set(), 0
    pending = [symbol]
    while pending:
        name = pending.pop()
        if name in seen:
            continue
        seen.add(name)
        body = functions.get(name)
        if body is None:
            problems.append(f"calls `{name}`, which is not in the library and not a math function")
            continue
        count += len(body)
        start, end = body[0][0], body[-1][0]
        # Registers holding a function address loaded from the GOT
        # (`mov cos@GOTPCREL(%rip),%r15` ... `call *%r15`). The code is straight-line
        # (a branch is a failure anyway), so tracking in program order is exact.
        loaded = {}
        for address, mnemonic, operands in body:
            where = f"{name}+{address - start:#x}: {mnemonic} {operands}".rstrip()
            if is_conditional(mnemonic):
                problems.append(f"conditional jump at {where}")
                continue
            base = mnemonic.split(",")[0]
            if not (base.startswith("call") or base in ("jmp", "jmpq")):
                got = GOT_LOAD.match(operands) if base.startswith("mov") else None
                destination = operands.rsplit(",", 1)[-1].split("#")[0].strip()
                if destination.startswith("%"):
                    loaded.pop(register(destination[1:]), None)
                if got:
                    loaded[register(got.group(2))] = got.group(3)
                continue
            direct = TARGET.match(operands)
            through = REGISTER_CALL.match(operands)
            if direct:
                address_to, target, offset = int(direct.group(1), 16), direct.group(2), direct.group(3)
                if base.startswith("j") and start <= address_to <= end:
                    continue  # an unconditional jump within the function
            elif through and register(through.group(1)) in loaded:
                target, offset = loaded[register(through.group(1))], None
            else:
                indirect = MEMORY_TARGET.search(operands)
                if not indirect:
                    problems.append(f"indirect {'call' if base.startswith('call') else 'jump'} at {where}")
                    continue
                target, offset = indirect.group(1), indirect.group(2)
            if base.startswith("call"):
                for clobbered in CALLER_SAVED:
                    loaded.pop(clobbered, None)
            callee = base_name(target)
            if callee in MATH:
                calls[callee] += 1
            elif offset or "@" in target:
                problems.append(f"call into `{target}{offset or ''}` at {where}")
            else:
                pending.append(target)
    return problems, calls, count


def main():
    arguments = sys.argv[1:]
    no_calls = "--no-calls" in arguments
    arguments = [a for a in arguments if a != "--no-calls"]
    if len(arguments) != 1:
        sys.exit(__doc__)
    library = arguments[0]
    functions = disassemble(library)
    expected = [f"{p}_{s}_{f}" for p in PLANTS for s in SCALARS for f in FUNCTIONS]
    found = sorted(name for name in functions if EXPORT.match(name))
    unlisted = sorted(set(found) - set(expected))
    passed, failed, all_calls = 0, 0, collections.Counter()
    for symbol in expected:
        if symbol not in functions:
            print(f"FAIL {symbol}: no such symbol in {library}")
            failed += 1
            continue
        problems, calls, count = check(symbol, functions)
        all_calls.update(calls)
        plant = symbol.split("_")[0]
        trig = sum(k for name, k in calls.items() if name.rstrip("f") in ("sin", "cos", "sincos"))
        if no_calls and calls:
            problems.append(f"calls {', '.join(sorted(calls))}, but a build with branch-free-trig may call nothing")
        if trig > TRIG[plant]:
            problems.append(f"{trig} calls of sin, cos or sincos, more than one sincos per coordinate "
                            f"({TRIG[plant]})")
        listed = ", ".join(f"{name} x{k}" for name, k in sorted(calls.items())) or "none"
        if problems:
            failed += 1
            print(f"FAIL {symbol} ({count} instructions; libm calls: {listed})")
            for problem in problems[:20]:
                print(f"     {problem}")
        else:
            passed += 1
            print(f"ok   {symbol} ({count} instructions, no conditional jump; libm calls: {listed})")
    canary = functions.get(CANARY)
    if canary is None or not any(problem.startswith("conditional jump") for problem in check(CANARY, functions)[0]):
        print(f"FAIL {CANARY}: the check finds no conditional jump in this loop, so it cannot be trusted "
              "(has objdump's output format changed?)")
        failed += 1
    else:
        print(f"ok   {CANARY}: the conditional jump of its loop is found (the check works)")
        passed += 1
    for symbol in unlisted:
        print(f"FAIL {symbol}: exported but not in check_branches.py's list; add it to FUNCTIONS")
        failed += 1
    print("libm calls over all functions: "
          + (", ".join(f"{name} x{k}" for name, k in sorted(all_calls.items())) or "none"))
    print(f"{passed} passed, {failed} failed")
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
