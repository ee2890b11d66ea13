"""Provenance of data/published/: transcribe the paper's tables from its extracted text.

This ran once to write data/published/*.json; it is kept so that anyone holding the
extracted text (shared/paper/ of the project, not distributed with the companion) can
see exactly how every number was read and which OCR slips were corrected. The JSON
files are the reference; this script is not part of the pipeline.

    python tools/transcribe_paper.py PATH/TO/sinou-2022-flutter-time-delay.txt

Each correction is recorded in the "corrections" list of the table it touches.
"""
import json
import re
import sys
from pathlib import Path

SOURCE = ("J.-J. Sinou, Flutter instability and active aeroelastic control with time delay "
          "for a two-dimensional airfoil, Eur. J. Mech. A/Solids 92 (2022) 104465, "
          "doi:10.1016/j.euromechsol.2021.104465 (CC BY 4.0)")
OUT = Path(__file__).resolve().parents[1] / "data" / "published"

NUM = r"[-–]?\d+(?:\.\d+)?"
CRIT = {"criterion": {"kind": "scalar", "decimals": 5,
                      "description": "|Im(lambda_i(tau(omega))) - omega| / omega, Eq. (27)"},
        "re_minus": {"kind": "scalar", "decimals": 5,
                     "description": "Re(lambda_i(tau_-(omega))), Eq. (26)"},
        "re_plus": {"kind": "scalar", "decimals": 5,
                    "description": "Re(lambda_i(tau_+(omega))), Eq. (26)"}}
TAU = {"tau_c": {"kind": "scalar", "decimals": 4, "unit": "s", "description": "critical time delay"},
       "omega_c": {"kind": "scalar", "decimals": 2, "unit": "rad/s",
                   "description": "angular frequency of the unstable mode at tau_c"}}


def num(s):
    return float(s.replace("–", "-"))


def matrix(text):
    """'[a b ; c d]' (';' or ':' between rows) -> [[a, b], [c, d]]."""
    rows = re.split(r"\s*[;:]\s*", text.strip().strip("[]"))
    return [[num(x) for x in r.split()] for r in rows]


def pair(text):
    """'-6.46 ± 27.95i' -> [-6.46, 27.95] (the pole of positive imaginary part)."""
    m = re.fullmatch(rf"\s*\$?\s*({NUM})\s*(?:±|\\pm)\s*({NUM})i\s*\$?\s*", text)
    return [num(m.group(1)), num(m.group(2))]


def same_case(extracted, case):
    """Whether an extracted case label reads as ``case`` ('30+' or '30-').

    The subscript sign is often lost: '30_' stands for 30-, '30_+' or '30+' for 30+.
    """
    v, sign = case[:-1], case[-1]
    forms = {"-": {v + "_", v + "_{-}", v + "-"}, "+": {v + "+", v + "_+", v + "_{+}"}}
    return extracted in forms[sign]


def block(lines, header, n):
    """The n lines that follow the first line starting with ``header``."""
    i = next(k for k, line in enumerate(lines) if line.startswith(header))
    return lines[i + 1:i + 1 + n]


def dumps(table):
    """JSON with one line per row, column and correction, for readable diffs."""
    def one(x):
        return json.dumps(x, ensure_ascii=False)

    parts = []
    for key, value in table.items():
        if isinstance(value, list) and value:
            body = ",\n".join(f"  {one(v)}" for v in value)
            parts.append(f" {one(key)}: [\n{body}\n ]")
        elif isinstance(value, dict) and value:
            body = ",\n".join(f"  {one(k)}: {one(v)}" for k, v in value.items())
            parts.append(f" {one(key)}: {{\n{body}\n }}")
        else:
            parts.append(f" {one(key)}: {one(value)}")
    return "{\n" + ",\n".join(parts) + "\n}\n"


def write(table):
    OUT.mkdir(parents=True, exist_ok=True)
    path = OUT / f"{table['id']}.json"
    path.write_text(dumps(table), encoding="utf-8")
    print(f"wrote {path.relative_to(OUT.parents[1])}: {len(table['rows'])} rows, "
          f"{len(table['corrections'])} corrections")


def table(id_, title, caption, row_key, columns, rows, corrections=(), notes=""):
    return {"id": id_, "title": title, "caption": caption, "source": f"{SOURCE}, {title}",
            "row_key": row_key, "columns": columns, "rows": rows,
            "corrections": list(corrections), "notes": notes}


def main(text_path):
    lines = Path(text_path).read_text(encoding="utf-8").splitlines()

    write(table(
        "table1", "Table 1", "Geometrical and physical parameters of the airfoil system.", [],
        {"s_p": {"kind": "scalar", "decimals": 0, "unit": "m"},
         "m": {"kind": "scalar", "decimals": 3, "unit": "kg"},
         "a_bar": {"kind": "scalar", "decimals": 4, "unit": "-"},
         "b": {"kind": "scalar", "decimals": 3, "unit": "m"},
         "k_alpha": {"kind": "scalar", "decimals": 3, "unit": "N m/rad"},
         "k_h": {"kind": "scalar", "decimals": 1, "unit": "N/m"},
         "c_alpha": {"kind": "scalar", "decimals": 3, "unit": "N s/rad"},
         "c_h": {"kind": "scalar", "decimals": 2, "unit": "N s/m"},
         "rho_a": {"kind": "scalar", "decimals": 3, "unit": "kg/m^3"},
         "I_cg": {"kind": "scalar", "decimals": 4, "unit": "kg m^2",
                  "description": "the constant of I_alpha = m x_alpha^2 + 0.0517"},
         "x_cg": {"kind": "scalar", "decimals": 4, "unit": "m",
                  "description": "the constant of x_alpha = 0.0873 - (1 + a_bar) b"}},
        [{"s_p": 1, "m": 2.049, "a_bar": -0.6847, "b": 0.135, "k_alpha": 6.833, "k_h": 2844.4,
          "c_alpha": 0.036, "c_h": 27.43, "rho_a": 1.225, "I_cg": 0.0517, "x_cg": 0.0873}],
        [{"row": "-", "column": "x_cg, I_cg", "extracted": "Notation '<i>x</i>' and 'mx_a^2'",
          "transcribed": "x_alpha and m x_alpha^2",
          "reason": "subscript alpha lost or read as 'a'"}],
        notes="I_alpha = m x_alpha^2 + 0.0517 kg m^2 and x_alpha = (0.0873 - (1 + a_bar) b) m "
              "are printed as formulas; their constants are stored as I_cg and x_cg."))

    t2 = block(lines, "Parameter\tValue", 6)
    vals = [ln.split("\t")[1] for ln in t2]
    write(table(
        "table2", "Table 2",
        "Poles for the uncontrolled and controlled systems without time delay and estimation "
        "of f and g for the controlled airfoil system with LQR at V = 30 m/s.", ["V"],
        {"V": {"kind": "index", "unit": "m/s"},
         **{k: {"kind": "pair", "decimals": 2, "unit": "1/s"} for k in
            ("lambda12_uncontrolled", "lambda34_uncontrolled", "lambda12_controlled",
             "lambda34_controlled")},
         "f": {"kind": "matrix", "decimals": 2}, "g": {"kind": "matrix", "decimals": 2}},
        [{"V": 30, "lambda12_uncontrolled": pair(vals[0]), "lambda34_uncontrolled": pair(vals[1]),
          "lambda12_controlled": pair(vals[2]), "lambda34_controlled": pair(vals[3]),
          "f": matrix(vals[4]), "g": matrix(vals[5])}],
        [{"row": "V=30", "column": "lambda12_uncontrolled, lambda34_uncontrolled",
          "extracted": "λ ^{uncontrolled} (subscripts lost)",
          "transcribed": "lambda_{1,2}^{uncontrolled}, lambda_{3,4}^{uncontrolled}",
          "reason": "row labels restored from the order of the rows and Table 5"}]))

    rows = []
    for ln in block(lines, "Order\tτ_c", 4):
        o, tau, om, c, rm, rp = ln.split("\t")
        rows.append({"order": int(o), "tau_c": num(tau), "omega_c": num(om), "criterion": num(c),
                     "re_minus": num(rm), "re_plus": num(rp)})
    write(table(
        "table3", "Table 3",
        "Estimation of the critical time delay tau_c and the associated angular frequency "
        "omega_c for the controlled airfoil system with LQR at V = 30 m/s.", ["order"],
        {"order": {"kind": "index", "description": "order p of the Taylor expansion"}, **TAU, **CRIT},
        rows))

    rows, corr = [], []
    for ln in block(lines, "V (m/s)\tf\tg", 36):
        v, f, g = ln.split("\t")
        rows.append({"V": int(v), "f": matrix(f), "g": matrix(g)})
        if ":" in f + g:
            corr.append({"row": f"V={v}", "column": "f, g", "extracted": f"{f}  {g}",
                         "transcribed": "';' between rows", "reason": "':' read for ';'"})
    write(table(
        "table4", "Table 4",
        "Estimation of f and g for the controlled airfoil system with LQR and by considering "
        "different speeds V from 25 m/s to 60 m/s.", ["V"],
        {"V": {"kind": "index", "unit": "m/s"}, "f": {"kind": "matrix", "decimals": 2},
         "g": {"kind": "matrix", "decimals": 2}}, rows, corr))

    rows, corr = [], []
    names = ("lambda12_uncontrolled", "lambda34_uncontrolled", "lambda12_controlled",
             "lambda34_controlled")
    for ln in block(lines, "V (m/s)\t$\\lambda_{1,2}", 36):
        v, *cells = ln.split("\t")
        fixed = []
        for name, c in zip(names, cells):
            good = c
            if "±" not in c and "\\pm" not in c:  # row 60: '15 92 + 33 51i', '-16.03 + 33.61i'
                good = re.sub(r"(\d+) (\d\d)", r"\1.\2", c).replace("+", "±")
                lost = "decimal points lost and " if good.replace("±", "+") != c else ""
                corr.append({"row": f"V={v}", "column": name, "extracted": c, "transcribed": good,
                             "reason": f"{lost}'+' read for '±'"})
            elif "–" in c:
                corr.append({"row": f"V={v}", "column": name, "extracted": c,
                             "transcribed": c.replace("–", "-"),
                             "reason": "en dash read for the minus sign"})
            fixed.append(pair(good))
        rows.append({"V": int(v), **dict(zip(names, fixed))})
    write(table(
        "table5", "Table 5",
        "Poles for the uncontrolled airfoil system and the controlled airfoil system with LQR "
        "and by considering different speeds V from 25 m/s to 60 m/s.", ["V"],
        {"V": {"kind": "index", "unit": "m/s"},
         **{k: {"kind": "pair", "decimals": 2, "unit": "1/s"} for k in names}}, rows, corr))

    rows = []
    for ln in block(lines, "V (m/s)\tOrder", 36):
        v, o, tau, om, c, rm, rp = ln.split("\t")
        rows.append({"V": int(v), "order": int(o), "tau_c": num(tau), "omega_c": num(om),
                     "criterion": num(c), "re_minus": num(rm), "re_plus": num(rp)})
    write(table(
        "table6", "Table 6",
        "Estimation of the critical time delay tau_c and the associated angular frequency "
        "omega_c for the controlled airfoil system with LQR and by considering different "
        "speeds V from 25 m/s to 60 m/s.", ["V"],
        {"V": {"kind": "index", "unit": "m/s"},
         "order": {"kind": "int", "description": "lowest order p of 3..6 meeting Eq. (27), eps = 1e-2"},
         **TAU, **CRIT}, rows))

    inf = None  # JSON null: the component is not weighted (Q_ii = 0)
    write(table(
        "table7", "Table 7", "Values of Q and R for the four cases under study.", ["case"],
        {"case": {"kind": "index"},
         "y_max": {"kind": "vector", "decimals": 3,
                   "description": "Bryson maxima of (h, alpha, h_dot, alpha_dot); null = not "
                                  "weighted (Q_ii = 0)"},
         "Q_diag": {"kind": "vector", "decimals": 0, "description": "diag(Q), Eq. (14)"},
         "R_diag": {"kind": "vector", "decimals": 0, "description": "diag(R); R = I_2x2"}},
        [{"case": 1, "y_max": [0.01, 0.01, inf, inf], "Q_diag": [1e4, 1e4, 0, 0], "R_diag": [1, 1]},
         {"case": 2, "y_max": [0.1, 0.1, inf, inf], "Q_diag": [1e2, 1e2, 0, 0], "R_diag": [1, 1]},
         {"case": 3, "y_max": [0.001, 0.001, inf, inf], "Q_diag": [1e6, 1e6, 0, 0], "R_diag": [1, 1]},
         {"case": 4, "y_max": [0.01, 0.01, 0.1, 0.1], "Q_diag": [1e4, 1e4, 1e2, 1e2],
          "R_diag": [1, 1]}],
        [{"row": "-", "column": "-", "extracted": "Table 2\t7", "transcribed": "Table 7",
          "reason": "a stray '2' in the caption"}],
        notes="Q is printed as diag(1/0.01^2, ...); Q_diag holds those values worked out."))

    write(table(
        "table8", "Table 8",
        "Estimation of f and g for the two cases 30+ and 30- and by considering the controlled "
        "airfoil system with the pole placement technique.", ["case"],
        {"case": {"kind": "index"}, "f": {"kind": "matrix", "decimals": 2},
         "g": {"kind": "matrix", "decimals": 2}},
        [{"case": "30+", "f": [[-5.35, 29.68], [-5.83, 22.95]],
          "g": [[-689.93, 2058.48], [-62.97, 1023.68]]},
         {"case": "30-", "f": [[-3.32, 39.13], [-6.56, 20.92]],
          "g": [[-696.55, 2978.33], [-913.60, 1003.73]]}],
        [{"row": "case=30+", "column": "f, g",
          "extracted": "[-5 35 29 68 · -5 83 22 95]	[-689 93 2058 48 · -62 97 1023 68]",
          "transcribed": "[-5.35 29.68 ; -5.83 22.95]	[-689.93 2058.48 ; -62.97 1023.68]",
          "reason": "decimal points lost and '·' read for ';'"},
         {"row": "case=30+, case=30-", "column": "case",
          "extracted": "the table is scattered over the page; the case labels are lost",
          "transcribed": "first row 30+, second row 30-",
          "reason": "as in the caption's order; and the exact delay margins of the two gains "
                    "are 0.0174 s at 36.68 rad/s and 0.0075 s at 23.45 rad/s, the values that "
                    "Table 9 gives for 30+ and 30-"}]))

    rows, corr = [], []
    for k, ln in enumerate(block(lines, "Case\tOrder", 8)):
        c, o, tau, om, cr, rm, rp = ln.split("\t")
        case = "30+" if k < 4 else "30-"
        if not same_case(c, case):
            corr.append({"row": f"case={case}, order={o}", "column": "case", "extracted": c,
                         "transcribed": case, "reason": "subscript + or - lost or misread"})
        rows.append({"case": case, "order": int(o), "tau_c": num(tau), "omega_c": num(om),
                     "criterion": num(cr), "re_minus": num(rm), "re_plus": num(rp)})
    write(table(
        "table9", "Table 9",
        "Estimation of the critical time delay tau_c and the associated angular frequency "
        "omega_c for the two cases 30- and 30+ and by considering the controlled airfoil system "
        "with the pole placement technique.", ["case", "order"],
        {"case": {"kind": "index"}, "order": {"kind": "index"}, **TAU, **CRIT}, rows, corr))

    def cases(header, n):
        out = []
        for k, ln in enumerate(block(lines, header, n)):
            c, *cells = ln.split("\t")
            v = re.match(r"\d+", c).group(0)
            out.append((f"{v}{'-' if k % 2 == 0 else '+'}", c, cells))
        return out

    rows, corr = [], []
    for case, c, (f, g) in cases("Case\tf\tg", 22):
        if not same_case(c, case):
            corr.append({"row": f"case={case}", "column": "case", "extracted": c, "transcribed": case,
                         "reason": "subscript lost or misread; rows alternate - and + by speed"})
        rows.append({"case": case, "V": int(case[:2]), "f": matrix(f), "g": matrix(g)})
    write(table(
        "table10", "Table 10",
        "Estimation of f and g for the controlled airfoil system with the pole placement "
        "technique and by considering different speeds V from 25 m/s to 35 m/s.", ["case"],
        {"case": {"kind": "index"}, "V": {"kind": "text", "unit": "m/s"},
         "f": {"kind": "matrix", "decimals": 2}, "g": {"kind": "matrix", "decimals": 2}}, rows, corr))

    rows, corr = [], []
    for case, c, (tau, om, cr, rm, rp) in cases("Case\tτ_c", 22):
        if not same_case(c, case):
            corr.append({"row": f"case={case}", "column": "case", "extracted": c, "transcribed": case,
                         "reason": "subscript lost or misread; rows alternate - and + by speed"})
        rows.append({"case": case, "V": int(case[:2]), "tau_c": num(tau), "omega_c": num(om),
                     "criterion": num(cr), "re_minus": num(rm), "re_plus": num(rp)})
    write(table(
        "table11", "Table 11",
        "Estimation of the critical time delay tau_c and the associated angular frequency "
        "omega_c for the controlled airfoil system with the pole placement technique and by "
        "considering different speeds V from 25 m/s to 35 m/s (order 5).", ["case"],
        {"case": {"kind": "index"}, "V": {"kind": "text", "unit": "m/s"}, **TAU, **CRIT}, rows, corr))

    q = []

    def quote(name, value, decimals, result, section, text, approximate=False, unit=""):
        q.append({"quantity": name, "value": value, "decimals": decimals, "unit": unit,
                  "result": result, "section": section, "approximate": approximate, "quote": text})

    quote("omega_I0", 10.94, 2, "fig2", "2", "omega_I,0 = 10.94 rad/s", unit="rad/s")
    quote("omega_II0", 37.70, 2, "fig2", "2", "omega_II,0 = 37.70 rad/s", unit="rad/s")
    quote("re_I0", -0.318, 3, "fig2", "2", "Re(lambda_I,0) = -0.318 (approximately)", True, "1/s")
    quote("re_II0", -7.066, 3, "fig2", "2", "Re(lambda_II,0) = -7.066 (approximately)", True, "1/s")
    quote("V_f", 23.46, 2, "fig2", "2", "flutter speed V_f = 23.46 m/s", unit="m/s")
    quote("omega_f", 24.32, 2, "fig2", "2", "omega_f ... is equal to 24.32 rad/s", unit="rad/s")
    quote("V_cross", 25.93, 2, "fig2", "2", "cross at the flow speed V = 25.93 m/s", unit="m/s")
    quote("omega_cross", 25.65, 2, "fig2", "2", "omega_I,V = omega_II,V = 25.65 rad/s", unit="rad/s")
    quote("fig4_omega", 38.8, 1, "fig4", "4.1",
          "angular frequency of the temporal response ... approximately equal to 38.8 rad/s",
          True, "rad/s")
    quote("tau_c_V60", 0.0150, 4, "table6", "4.2", "smallest value equal to 0.0150 s (V = 60 m/s)",
          unit="s")
    quote("omega_c_V25", 33.94, 2, "table6", "4.2", "from 33.94 rad/s for V = 25 m/s", unit="rad/s")
    quote("omega_c_V60", 69.76, 2, "table6", "4.2", "to 69.76 rad/s for V = 60 m/s", unit="rad/s")
    quote("omega_0_V30", 27.14, 2, "fig7", "4.3",
          "omega_0 = 27.14 rad/s at V = 30 m/s for mode I", unit="rad/s")
    quote("fig7_tau_c_group_minus", 0.0075, 4, "fig7", "4.3",
          "critical time delay around 0.0075 s", True, "s")
    quote("fig7_tau_c_group_plus", 0.0175, 4, "fig7", "4.3",
          "critical time delay around 0.0175 s", True, "s")
    # Signs the text states (Sec. 4.3): +1 for Delta omega_c > 0, -1 for < 0.
    quote("fig7_sign_delta_omega_group_0075", 1, 0, "fig7", "4.3",
          "for the first category [around 0.0075 s] there is an increase of the angular "
          "frequency ... (i.e. Delta omega_c > 0)")
    quote("fig7_sign_delta_omega_group_0175", -1, 0, "fig7", "4.3",
          "while for the second category [around 0.0175 s] a decrease of omega_c is obtained "
          "(i.e. Delta omega_c < 0)")
    quote("sign_delta_omega_30plus", 1, 0, "fig7", "4.3",
          "The first one denoted by 30+ corresponds to the case for which Delta omega_c > 0")
    quote("sign_delta_omega_30minus", -1, 0, "fig7", "4.3",
          "the second one denoted by 30- for the case Delta omega_c < 0")
    quote("fig9_tau_mode_crossing_30minus", 0.002, 3, "fig9", "4.3",
          "crossing between modes I and II at tau ~ 0.002 s (case 30-)", True, "s")
    quote("fig11_omega_30plus", 36.7, 1, "fig11", "4.3",
          "approximately equal to 36.7 rad/s ... for case 30+", True, "rad/s")
    quote("fig11_omega_30minus", 23.4, 1, "fig11", "4.3",
          "approximately equal to 23.4 rad/s ... for case 30-", True, "rad/s")
    write(table(
        "text", "Text", "Numbers quoted in the text of the paper.", ["quantity"],
        {"quantity": {"kind": "index"}, "value": {"kind": "scalar", "decimals": "per row"},
         "decimals": {"kind": "text"}, "unit": {"kind": "text"}, "result": {"kind": "text"},
         "section": {"kind": "text"}, "approximate": {"kind": "text"}, "quote": {"kind": "text"}},
        q, notes="'approximate' marks numbers the text gives as approximate (~); they are "
                 "compared at their printed precision unless airfoil_delay.paper.regression.TEXT_RULES "
                 "states a tolerance. Signs are +1 / -1 with 0 decimals."))


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else
         Path(__file__).resolve().parents[2] / "shared" / "paper" / "sinou-2022-flutter-time-delay.txt")
