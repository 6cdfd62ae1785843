"""The standard LTL pattern families, as Spot's ``genltl`` prints them, with Spot's sizes.

``DAC``: the specification patterns of Dwyer, Avrunin and Corbett (FMSP'98), 55 formulas
(``genltl --dac-patterns``); ``SB``: Somenzi and Bloem's (CAV'00) 27 formulas (``--sb-patterns``);
``EH``: Etessami and Holzmann's (CONCUR'00) 12 formulas (``--eh-patterns``). Each entry is
``(formula, states)``: the text exactly as Spot 2.9.4's ``genltl`` prints it (spacing-free prefix
operators: ``G!p0``, ``XFp1``), and the number of states of the state-based Büchi automaton of
Spot 2.9.4's ``ltl2tgba -B`` (default ``--high`` optimisation). Source: Spot 2.9.4, built from its
source release and run on these formulas; totals 214, 83 and 43 states.
"""

from __future__ import annotations

DAC: tuple[tuple[str, int], ...] = (
    ("G!p0", 1),
    ("Fp0 -> (!p1 U p0)", 3),
    ("G(p0 -> G!p1)", 2),
    ("G((p0 & !p1 & Fp1) -> (!p2 U p1))", 3),
    ("G((p0 & !p1) -> (!p2 W p1))", 2),
    ("Fp0", 2),
    ("!p0 W (!p0 & p1)", 2),
    ("G!p0 | F(p0 & Fp1)", 3),
    ("G((p0 & !p1) -> (!p1 W (!p1 & p2)))", 2),
    ("G((p0 & !p1) -> (!p1 U (!p1 & p2)))", 2),
    ("!p0 W (p0 W (!p0 W (p0 W G!p0)))", 5),
    (
        "Fp0 -> ((!p0 & !p1) U (p0 | ((!p0 & p1) U (p0 | ((!p0 & !p1) U (p0 | ((!p0 & "
        "p1) U (p0 | (!p1 U p0)))))))))",
        7,
    ),
    ("Fp0 -> (!p0 U (p0 & (!p1 W (p1 W (!p1 W (p1 W G!p1))))))", 6),
    (
        "G((p0 & Fp1) -> ((!p1 & !p2) U (p1 | ((!p1 & p2) U (p1 | ((!p1 & !p2) U (p1 | "
        "((!p1 & p2) U (p1 | (!p2 U p1))))))))))",
        7,
    ),
    (
        "G(p0 -> ((!p1 & !p2) U (p2 | ((p1 & !p2) U (p2 | ((!p1 & !p2) U (p2 | ((p1 & "
        "!p2) U (p2 | (!p1 W p2) | Gp1)))))))))",
        6,
    ),
    ("Gp0", 1),
    ("Fp0 -> (p1 U p0)", 3),
    ("G(p0 -> Gp1)", 2),
    ("G((p0 & !p1 & Fp1) -> (p2 U p1))", 3),
    ("G((p0 & !p1) -> (p2 W p1))", 2),
    ("!p0 W p1", 2),
    ("Fp0 -> (!p1 U (p0 | p2))", 3),
    ("G!p0 | F(p0 & (!p1 W p2))", 5),
    ("G((p0 & !p1 & Fp1) -> (!p2 U (p1 | p3)))", 3),
    ("G((p0 & !p1) -> (!p2 W (p1 | p3)))", 2),
    ("G(p0 -> Fp1)", 2),
    ("Fp0 -> ((p1 -> (!p0 U (!p0 & p2))) U p0)", 3),
    ("G(p0 -> G(p1 -> Fp2))", 3),
    ("G((p0 & !p1 & Fp1) -> ((p2 -> (!p1 U (!p1 & p3))) U p1))", 3),
    ("G((p0 & !p1) -> ((p2 -> (!p1 U (!p1 & p3))) W p1))", 3),
    ("Fp0 -> (!p0 U (!p0 & p1 & X(!p0 U p2)))", 3),
    ("Fp0 -> (!p1 U (p0 | (!p1 & p2 & X(!p1 U p3))))", 4),
    ("G!p0 | (!p0 U ((p0 & Fp1) -> (!p1 U (!p1 & p2 & X(!p1 U p3)))))", 4),
    ("G((p0 & Fp1) -> (!p2 U (p1 | (!p2 & p3 & X(!p2 U p4)))))", 4),
    ("G(p0 -> (Fp1 -> (!p1 U (p2 | (!p1 & p3 & X(!p1 U p4))))))", 3),
    ("F(p0 & XFp1) -> (!p0 U p2)", 3),
    ("Fp0 -> (!(!p0 & p1 & X(!p0 U (!p0 & p2))) U (p0 | p3))", 4),
    ("G!p0 | (!p0 U (p0 & (F(p1 & XFp2) -> (!p1 U p3))))", 4),
    ("G((p0 & Fp1) -> (!(!p1 & p2 & X(!p1 U (!p1 & p3))) U (p1 | p4)))", 4),
    ("G(p0 -> ((!(!p1 & p2 & X(!p1 U (!p1 & p3))) U (p1 | p4)) | G!(p2 & XFp3)))", 3),
    ("G((p0 & XFp1) -> XF(p1 & Fp2))", 4),
    ("Fp0 -> (((p1 & X(!p0 U p2)) -> X(!p0 U (p2 & Fp3))) U p0)", 6),
    ("G(p0 -> G((p1 & XFp2) -> X(!p2 U (p2 & Fp3))))", 5),
    ("G((p0 & Fp1) -> (((p2 & X(!p1 U p3)) -> X(!p1 U (p3 & Fp4))) U p1))", 13),
    (
        "G(p0 -> (((p1 & X(!p2 U p3)) -> X(!p2 U (p3 & Fp4))) U (p2 | G((p1 & X(!p2 U "
        "p3)) -> X(!p2 U (p3 & Fp4))))))",
        9,
    ),
    ("G(p0 -> F(p1 & XFp2))", 5),
    ("Fp0 -> ((p1 -> (!p0 U (!p0 & p2 & X(!p0 U p3)))) U p0)", 4),
    ("G(p0 -> G(p1 -> (p2 & XFp3)))", 4),
    ("G((p0 & Fp1) -> ((p2 -> (!p1 U (!p1 & p3 & X(!p1 U p4)))) U p1))", 4),
    ("G(p0 -> ((p1 -> (!p2 U (!p2 & p3 & X(!p2 U p4)))) U (p2 | G(p1 -> (p3 & XFp4)))))", 7),
    ("G(p0 -> F(p1 & !p2 & X(!p2 U p3)))", 5),
    ("Fp0 -> ((p1 -> (!p0 U (!p0 & p2 & !p3 & X((!p0 & !p3) U p4)))) U p0)", 4),
    ("G(p0 -> G(p1 -> (p2 & !p3 & X(!p3 U p4))))", 4),
    ("G((p0 & Fp1) -> ((p2 -> (!p1 U (!p1 & p3 & !p4 & X((!p1 & !p4) U p5)))) U p1))", 4),
    (
        "G(p0 -> ((p1 -> (!p2 U (!p2 & p3 & !p4 & X((!p2 & !p4) U p5)))) U (p2 | G(p1 -> "
        "(p3 & !p4 & X(!p4 U p5))))))",
        7,
    ),
)

SB: tuple[tuple[str, int], ...] = (
    ("p0 U p1", 2),
    ("p0 U (p1 U p2)", 3),
    ("!(p0 U (p1 U p2))", 3),
    ("GFp0 -> GFp1", 4),
    ("Fp0 U Gp1", 3),
    ("Gp0 U p1", 4),
    ("!(Fp0 <-> Fp1)", 3),
    ("!(GFp0 -> GFp1)", 3),
    ("!(GFp0 <-> GFp1)", 5),
    ("p0 R (p0 | p1)", 2),
    ("(Xp0 U Xp1) | !X(p0 U p1)", 1),
    ("(Xp0 U p1) | !X(p0 U (p0 & p1))", 1),
    ("G(p0 -> Fp1) & ((Xp0 U p1) | !X(p0 U (p0 & p1)))", 2),
    ("G(p0 -> Fp1) & ((Xp0 U Xp1) | !X(p0 U p1))", 2),
    ("G(p0 -> Fp1)", 2),
    ("!G(p0 -> X(p1 R p2))", 3),
    ("!(FGp0 | FGp1)", 3),
    ("G(Fp0 & Fp1)", 3),
    ("Fp0 & F!p0", 4),
    ("(p0 & Xp1) R X(((p2 U p3) R p0) U (p2 R p0))", 5),
    ("Gp2 | (G(p0 | GFp1) & G(p2 | GF!p1)) | Gp0", 6),
    ("Gp0 | Gp2 | (G(p0 | FGp1) & G(p2 | FG!p1))", 3),
    ("!(Gp2 | (G(p0 | GFp1) & G(p2 | GF!p1)) | Gp0)", 6),
    ("!(Gp0 | Gp2 | (G(p0 | FGp1) & G(p2 | FG!p1)))", 4),
    ("G(p0 | XGp1) & G(p2 | XG!p1)", 3),
    ("G(p0 | (Xp1 & X!p1))", 1),
    ("p0 | (p1 U p0)", 2),
)

EH: tuple[tuple[str, int], ...] = (
    ("p0 U (p1 & Gp2)", 2),
    ("p0 U (p1 & X(p2 U p3))", 3),
    ("p0 U (p1 & X(p2 & F(p3 & XF(p4 & XF(p5 & XFp6)))))", 7),
    ("F(p0 & XGp1)", 2),
    ("F(p0 & X(p1 & XFp2))", 4),
    ("F(p0 & X(p1 U p2))", 3),
    ("FGp0 | GFp1", 4),
    ("G(p0 -> (p1 U p2))", 2),
    ("G(p0 & XF(p1 & XF(p2 & XFp3)))", 4),
    ("GFp0 & GFp1 & GFp2 & GFp3 & GFp4", 6),
    ("(p0 U (p1 U p2)) | (p1 U (p2 U p0)) | (p2 U (p0 U p1))", 2),
    ("G(p0 -> (p1 U (Gp2 | Gp3)))", 4),
)
