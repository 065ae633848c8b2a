# cga export, format 1: Pybricks MicroPython for the ev3 hub
# Wiring: left motor B, right motor C; left light sensor S1,
# right light sensor S3 (ambient), front bumper S2 (touch).
# Run: pybricksdev run ble program.py   (or paste it into code.pybricks.com)
"""An evolved multi-loop program (Parker & Georgescu): genes are loops, branches jump."""

from pybricks.parameters import Port
from pybricks.ev3devices import ColorSensor, TouchSensor, Motor
from pybricks.tools import wait

left = Motor(Port.B)
right = Motor(Port.C)
light_left = ColorSensor(Port.S1)
light_right = ColorSensor(Port.S3)
bumper = TouchSensor(Port.S2)
TURN_MS = 300  # the light instruction's turn: 30 degrees


def s1() -> int:
    """The left light sensor, percent."""
    return int(light_left.ambient())


def s3() -> int:
    """The right light sensor, percent."""
    return int(light_right.ambient())


def bumped() -> bool:
    """The front bumper is pressed."""
    return bool(bumper.pressed())


def light_instruction() -> bool:
    """S1<S3 (Section IV.A): turn toward the brighter beam, then drive forward."""
    a, b = s1(), s3()
    if a != b:
        clockwise = a < b
        left.dc(100 if clockwise else -100)
        right.dc(-100 if clockwise else 100)
        wait(TURN_MS)
    left.dc(100)
    right.dc(100)
    return a < b


def gene_0() -> int:
    """Gene 0: loop count 11 (three times); the branch leaves the gene."""
    left.dc(100)                      # 000000101 OnFwd(OUT_A)
    wait(2000)                        # 000011000 Wait(200)
    wait(200)                         # 000000010 Wait(20)
    if bumped() and s1() < s3():      # 100000110 if (BUMPED && S1 < S3) goto gene_0; else goto gene_6
        return 0
    return 6
    # 000000101 OnFwd(OUT_A) (never runs: after the branch)
    # 000000110 OnFwd(OUT_C) (never runs: after the branch)


def gene_1() -> int:
    """Gene 1: loop count 10 (twice)."""
    for _ in range(2):
        wait(100)                         # 000000001 Wait(10)
        left.dc(100)                      # 000000101 OnFwd(OUT_A)
        wait(500)                         # 000000011 Wait(50)
        wait(1000)                        # 000000111 Wait(100)
        left.dc(-100)                     # 000011001 OnRev(OUT_A)
        wait(5000)                        # 000011111 Wait(500)
    return 2


def gene_2() -> int:
    """Gene 2: loop count 00 (forever); the branch leaves the gene."""
    return 5                          # 000111101 goto gene_5
    # 000011111 Wait(500) (never runs: after the branch)
    # 000011010 OnRev(OUT_C) (never runs: after the branch)
    # 000011001 OnRev(OUT_A) (never runs: after the branch)
    # 101000001 if (BUMPED && S1 > S3) goto gene_0; else goto gene_1 (never runs: after the branch)
    # 000011010 OnRev(OUT_C) (never runs: after the branch)


def gene_3() -> int:
    """Gene 3: loop count 11 (three times); the branch leaves the gene."""
    right.dc(100)                     # 000000110 OnFwd(OUT_C)
    wait(5000)                        # 000011111 Wait(500)
    wait(2000)                        # 000011000 Wait(200)
    if bumped() and s1() > s3():      # 101101101 if (BUMPED && S1 > S3) goto gene_5; else goto gene_5
        return 5
    return 5
    # 000000101 OnFwd(OUT_A) (never runs: after the branch)
    # 000000011 Wait(50) (never runs: after the branch)


def gene_4() -> int:
    """Gene 4: loop count 10 (twice); the branch leaves the gene."""
    left.brake()                      # 000011101 Off(OUT_A)
    return 3                          # 000111011 goto gene_3
    # 000011000 Wait(200) (never runs: after the branch)
    # 101011011 if (BUMPED && S1 > S3) goto gene_3; else goto gene_3 (never runs: after the branch)
    # 000000110 OnFwd(OUT_C) (never runs: after the branch)
    # 001000010 if (S1 < S3) goto gene_0; else goto gene_2 (never runs: after the branch)


def gene_5() -> int:
    """Gene 5: loop count 00 (forever); the branch leaves the gene."""
    return 1                          # 000111001 goto gene_1
    # 000011010 OnRev(OUT_C) (never runs: after the branch)
    # 000000111 Wait(100) (never runs: after the branch)
    # 000000010 Wait(20) (never runs: after the branch)
    # 010000011 if (BUMPED) goto gene_0; else goto gene_3 (never runs: after the branch)
    # 000011000 Wait(200) (never runs: after the branch)


def gene_6() -> int:
    """Gene 6: loop count 01 (once); the branch leaves the gene."""
    left.dc(-100)                     # 000011001 OnRev(OUT_A)
    if light_instruction():           # 001010100 if (S1 < S3) goto gene_2; else goto gene_4
        return 2
    return 4
    # 000000110 OnFwd(OUT_C) (never runs: after the branch)
    # 000000011 Wait(50) (never runs: after the branch)
    # 000011010 OnRev(OUT_C) (never runs: after the branch)
    # 000000111 Wait(100) (never runs: after the branch)


def main() -> None:
    """Run from gene 0 until a gene sends control past the last one (7: halt)."""
    genes = [gene_0, gene_1, gene_2, gene_3, gene_4, gene_5, gene_6]
    gene = 0
    while gene < 7:
        gene = genes[gene]()
    left.brake()
    right.brake()


main()
