#!/usr/bin/env python3
"""Curates volperf's GPU catalog from the shared GPU data (Python 3 standard library only).

    scripts/curate-catalog.py ../shared/data/gpus            # writes db/catalog/
    scripts/curate-catalog.py ../shared/data/gpus --check    # only reports what it would write

Run by hand when the sources or the rules below change; never at build or test time. Every rule,
exclusion and correction lives in this file and is described in db/catalog/README.md, so the output
can be regenerated and audited. The script stops when a correction no longer matches its source value
or a selected row fits no market segment, so a changed source cannot slip through unreviewed.
"""
import argparse
import csv
import os
import re
import sys
from collections import Counter, defaultdict

CUTOFF = "2016-12-01"  # "the last ten years" as of 2026-12
SPEC_FILE, PRICE_FILE, THESIS_FILE = "catalog-specs.csv", "release-prices.csv", "thesis-table-4.6.csv"
SPEC_SOURCE = "catalog-specs.csv"     # TechPowerUp-derived figures via the RightNow GPU database
PRICE_SOURCE = "release-prices.csv"   # Wikipedia launch prices via owensgroup/gpustats
FP32_TOLERANCE = 0.10
COLUMNS = ["vendor", "name", "architecture", "segment", "stream_processors", "boost_clock_mhz", "bandwidth_gbs",
           "fp32_gflops", "vram_gb", "price_usd", "release_date", "spec_source", "price_source", "flags", "notes"]
VENDORS = {"nvidia": "NVIDIA", "amd": "AMD", "intel": "Intel"}

# Classes of parts nobody buys as a discrete card for visualization or compute; matched on the source name.
CLASS_RULES = [
    (r"\bMobile\b|\bMax-Q\b|^GeForce MX\d|\b[A-Z]?\d{2,4}[MS]( XT)?$|\bTiM$", "notebook GPU"),
    (r"Vega M G[HL]$", "on-package GPU of Intel's Kaby Lake-G processors"),
    (r"Embedded|\bE9\d{3}\b|^DRIVE |^Jetson |^GB10$", "embedded module or SoC"),
    (r"Xbox|Playstation|Switch|Steam Deck|Atari|Subor|AeroBox|^Ryzen ", "console, handheld or APU"),
    (r"^CMP \d|^P10[246]", "mining card (no display outputs, reduced PCIe)"),
    (r"^GRID |-\d+Q$", "virtual GPU profile, not a card"),
    (r"\bOEM\b", "OEM-only part"),
    (r"^Radeon Pro (5\d\dX?|Vega (16|20|48|56|64X?)|5300|5500 XT|5700( XT)?|W5500X|W5700X|W6600X|W6800X( Duo)?"
     r"|W6900X|Vega II( Duo)?)$", "Apple-only part (iMac or Mac Pro MPX module)"),
    (r"^Radeon (5[2-5]0X?|6[1-4]0)\b|^Radeon RX 5[4-8]0X\b|^Radeon 550X 640SP$", "OEM or notebook entry-level rebrand"),
    (r" (GA|AD|TU|GP|GK|GM)\d{3}$", "same product on another die (figures of the base product)"),
]

# Names the class rules would drop but that are cards people buy, with the reason.
KEEP = {"RTX PRO 6000 Blackwell Max-Q": "a 300 W workstation card (Max-Q Workstation Edition), not a notebook part"}

# Named exclusions the class rules cannot express; each with its reason.
EXCLUDE = {
    "Radeon Instinct MI300": "placeholder entry (dated 2023-01-04 with MI250X-like figures); no such product",
    "Radeon Instinct MI200": "family name, not a product; figures equal the MI210",
    "Radeon Instinct MI300A": "APU (CPU and GPU in one package); source figures are copied from the MI300X",
    "Arctic Sound 1T": "cancelled prototype (became the Data Center GPU Flex series)",
    "Arctic Sound 2T": "cancelled prototype (became the Data Center GPU Flex series)",
    "Arctic Sound-M": "codename of the Data Center GPU Flex 170, listed separately",
    "Arc A350": "no desktop A350 exists (the A350M is a notebook part); placeholder date 2022-01-01",
    "Iris Xe MAX Graphics": "notebook GPU",
    "Xe DG1": "OEM-only entry card sold inside pre-built PCs",
    "H3C XG310": "server board carrying four DG1 GPUs for cloud gaming",
    "Data Center GPU Max Subsystem": "four-GPU OAM subsystem; the Max 1550 row has the per-GPU figures",
    "GeForce RTX 3060 3840SP": "configuration never sold at retail",
    "GeForce RTX 3080 Ti 20 GB": "cancelled before launch; never sold at retail",
    "GeForce RTX 4010": "not an announced product; figures and date copy the RTX A400",
    "TITAN V CEO Edition": "not sold (a give-away edition)",
    "Tesla V100 DGXS 16 GB": "only sold inside the DGX Station",
    "Tesla V100 DGXS 32 GB": "only sold inside the DGX Station",
    "Tesla V100 SXM3 32 GB": "only sold inside DGX-2 / HGX-2 systems",
    "Tesla PG500-216": "engineering board number, not a product",
    "Tesla PG503-216": "engineering board number, not a product",
    "PG506-207": "engineering board number, not a product",
    "PG506-217": "engineering board number, not a product",
    "PG506-232": "engineering board number, not a product",
    "PG506-242": "engineering board number, not a product",
    "Tesla T10 16 GB": "cloud-gaming board not sold separately; placeholder date 2020-01-01",
    "A100X": "converged accelerator (GPU with DPU), a niche variant of the A100",
    "A30X": "converged accelerator (GPU with DPU), a niche variant of the A30",
    "H100 CNX": "converged accelerator (GPU with DPU), a niche variant of the H100",
    "L40 CNX": "converged accelerator (GPU with DPU), a niche variant of the L40",
    "L40G": "24 GB variant of the L40 without a public data sheet",
    "A10M": "variant without a public NVIDIA data sheet",
    "H100 PCIe 96 GB": "OEM/regional variant without a public NVIDIA data sheet",
    "H100 SXM5 64 GB": "OEM/regional variant without a public NVIDIA data sheet",
    "H100 SXM5 94 GB": "OEM/regional variant without a public NVIDIA data sheet",
    "H100 SXM5 96 GB": "OEM/regional variant without a public NVIDIA data sheet",
    "B200": "source figures describe one of the package's two dies (90 GB, 4.1 TB/s); no per-package figures "
            "in our sources",
    "B300": "source figures describe one of the package's two dies; no per-package figures in our sources",
    "Radeon Pro V340 16 GB": "dual-GPU server board; source mixes per-GPU and per-board figures",
    "Radeon Pro V340 8 GB": "dual-GPU server board; source mixes per-GPU and per-board figures",
    "Radeon Pro Duo Polaris": "dual-GPU board; source mixes per-GPU shaders with per-board memory",
    "Radeon R7 350 640SP": "2019 OEM re-release of a 2013 GCN 1.0 part",
    "Radeon RX 460 1024SP": "China-market variant",
    "Radeon RX 560 XT": "China-market variant",
    "Radeon RX 560D": "China-market variant",
    "Radeon RX 560DX": "China-market variant",
    "Radeon RX 580 2048SP": "China-market variant",
    "Radeon RX 580G": "China-market variant",
    "Radeon RX 590 GME": "China-market variant",
    "Radeon RX 550 512SP": "lower-clocked OEM variant of the RX 550",
}
# Export-control variants sold only in China: not a purchasing option for most users.
for name in ["GeForce RTX 4090 D", "GeForce RTX 5090 D", "GeForce RTX 5090 D V2", "H800 PCIe 80 GB", "H800 SXM5",
             "A800 SXM4 80 GB", "A800 PCIe 40 GB", "A800 PCIe 80 GB", "L20", "Radeon Instinct MI308X",
             "Radeon PRO W7900D", "Radeon AI PRO 9600D", "RTX 6000D", "RTX PRO 6000D Blackwell Max-Q"]:
    EXCLUDE[name] = "export-control variant sold only in China"

# Source values checked against our other sources or vendor data sheets. (name, column, source value, new
# value, reason). The script stops when the source value changes, so each correction is re-reviewed.
CORRECTIONS = [
    ("Radeon Instinct MI300X", "bw", "10300.0", "5300.0",
     "AMD's MI300X data sheet gives 5.3 TB/s (8 HBM3 stacks); the source doubles it"),
    ("Radeon Instinct MI325X", "bw", "10300.0", "6000.0",
     "AMD's MI325X data sheet gives 6 TB/s HBM3E; the source copies the MI300X's (doubled) figure"),
    ("Radeon Instinct MI325X", "mem", "288.0", "256.0",
     "AMD's MI325X data sheet gives 256 GB HBM3E; 288 GB is the MI350 series"),
    ("Tesla V100 SXM2 16 GB", "release", "2019-11-26", "2017-06-21",
     "the SXM2 V100 shipped with the PCIe card in 2017 (date of the source's V100 PCIe 16 GB row); the source "
     "date is the V100S's"),
    ("Tesla V100 SXM2 16 GB", "bw", "1130.0", "898.0",
     "NVIDIA's V100 data sheet gives one SXM2 specification for 16 and 32 GB (900 GB/s); the source carries "
     "V100S figures; value of the source's own V100 SXM2 32 GB row"),
    ("Tesla V100 SXM2 16 GB", "boost", "1597.0", "1530.0",
     "clpeak-measured.csv reports 1530 MHz for Tesla V100-SXM2-16GB, as for the SXM2 32 GB row"),
    ("Tesla V100 SXM2 16 GB", "fp32", "16.35", "15.67",
     "2 x 5120 x 1530 MHz, the V100 SXM2 figure (NVIDIA data sheet: 15.7 TFLOPS)"),
    ("Quadro P1000", "shaders", "512", "640",
     "release-prices.csv (Wikipedia) and NVIDIA's P1000 data sheet give 640 CUDA cores; the source's 512 "
     "cores, 96 GB/s and 1.43 TFLOPS are another card's"),
    ("Quadro P1000", "bw", "96.13", "82.0", "release-prices.csv (Wikipedia) and NVIDIA's data sheet: 82 GB/s"),
    ("Quadro P1000", "fp32", "1.43", "1.894", "release-prices.csv (Wikipedia): 1894 GFLOPS (NVIDIA: 1.9 TFLOPS)"),
    ("Quadro P1000", "boost", "1392.0", "1480.0", "1894 GFLOPS / (2 x 640): the boost clock the FLOPS imply"),
    ("Arc A770", "bw", "512.0", "560.0",
     "Intel's specification of the 16 GB A770 gives 17.5 Gbps on 256 bits = 560 GB/s; 512 GB/s is the 8 GB card"),
]

# Prices the name matcher cannot assign on its own: two spec rows that differ only in memory size while the
# price table has no memory column. (spec name -> (price model, launch date), reason)
PRICE_OVERRIDES = {
    "GeForce RTX 4060 Ti 8 GB": (("GeForce RTX 4060 Ti", "2023-05-24"),
                                 "8 GB card launched in May 2023, the 16 GB card in July"),
    "GeForce RTX 4060 Ti 16 GB": (("GeForce RTX 4060 Ti", "2023-07-18"),
                                  "16 GB card launched in July 2023"),
    "GeForce RTX 5060 Ti 8 GB": (("GeForce RTX 5060 Ti", "379.0"), "the lower of the two prices is the 8 GB card"),
    "GeForce RTX 5060 Ti 16 GB": (("GeForce RTX 5060 Ti", "429.0"), "the higher of the two prices is the 16 GB card"),
    "Radeon RX 9060 XT 8 GB": (("Radeon RX 9060 XT", "299.0"), "the one price row is AMD's 8 GB launch price"),
    "Radeon RX 9060 XT 16 GB": (None, "the 16 GB card launched at a higher price not in our sources"),
}

# Source "Model" names that differ from the spec names only in words.
PRICE_ALIASES = {
    "rtx pro 6000 blackwell workstation": "rtx pro 6000 blackwell",
    "rtx pro 6000 blackwell max-q workstation": "rtx pro 6000 blackwell max-q",
}


def norm(name):
    """Name key shared by specs and prices: case, footnote marks, die names, memory-size spelling."""
    s = name.lower()
    s = re.sub(r"\[[a-z0-9]+\]", "", s)
    s = re.sub(r"\((liquid[- ]cooled)\)", " liquid", s)
    s = re.sub(r"\([^)]*\)", "", s)
    s = re.sub(r"\bliquid cooling\b|\bwatercooled\b", "liquid", s)
    s = re.sub(r"(\d+)\s*gb\b", r"\1gb", s)
    s = re.sub(r"\bedition\b", "", s)
    s = re.sub(r"\s+", " ", s).strip()
    return PRICE_ALIASES.get(s, s)


def base_name(key):
    """The product family a memory-size or memory-type variant belongs to ("rtx 3060 12gb" -> "rtx 3060")."""
    return re.sub(r"( \d+gb| \d+sp| gddr6x?| gddr5x?)+$", "", key)


def num(text):
    return float(text) if text not in ("", None) else None


def fmt(x, digits=1):
    if x is None:
        return ""
    r = round(x, digits)
    return str(int(r)) if r == int(r) else f"{r:.{digits}f}".rstrip("0")


def read_csv(path):
    with open(path, newline="", encoding="utf-8") as f:
        return list(csv.DictReader(f))


def segment_of(vendor, name):
    if re.match(r"^(Tesla |[AHL]\d+[A-Z]?\b|Radeon Instinct |Data Center GPU |Radeon PRO V\d|Radeon Pro V\d)", name):
        return "datacenter"
    if re.match(r"^(Quadro |RTX A\d|RTX \d{3,4} .*Ada|RTX PRO |T\d{3,4}\b|Radeon Pro |Radeon PRO |Radeon AI PRO |"
                r"Arc Pro |Radeon Vega Frontier)", name):
        return "workstation"
    if re.match(r"^(GeForce |TITAN |Radeon RX |Radeon VII$|Arc [AB]\d)", name):
        return "desktop"
    return None


def select(specs):
    """Rows of the last ten years from the three vendors, minus the classes and names above."""
    kept, excluded = [], []
    for r in specs:
        if r["vendor"] not in VENDORS or r["release"] < CUTOFF:
            continue
        reason = EXCLUDE.get(r["name"])
        if reason is None and r["name"] not in KEEP:
            reason = next((why for pattern, why in CLASS_RULES if re.search(pattern, r["name"])), None)
        (excluded if reason else kept).append((r, reason))
    unused = set(EXCLUDE) - {r["name"] for r, _ in excluded}
    if unused:
        sys.exit(f"named exclusions not found in the source: {sorted(unused)}")
    return [r for r, _ in kept], [(r, why) for r, why in excluded]


def same_figures(a, b):
    if a["vendor"] != b["vendor"] or a["shaders"] != b["shaders"] or a["mem"] != b["mem"]:
        return False
    return all(abs(float(a[k]) - float(b[k])) <= 0.01 * float(b[k]) for k in ("bw", "fp32", "boost"))


def variant_name(child, parent):
    """"Tesla T4G" of "Tesla T4", "RTX PRO 6000 Blackwell Server" of "RTX PRO 6000 Blackwell"."""
    if child == parent or not child.startswith(parent):
        return False
    rest = child[len(parent):]
    return rest.startswith(" ") or (rest.isalpha() and len(rest) <= 2)


def drop_duplicates(rows, specs):
    """A variant whose name extends another row's name and whose figures agree within 1 %: a duplicate of a
    selected row, or a re-release of a product from before the window."""
    kept, dropped = [], []
    for r in rows:
        parent = next((p for p in rows if variant_name(r["name"], p["name"]) and same_figures(r, p)), None)
        older = next((p for p in specs if p["release"] < CUTOFF and variant_name(r["name"], p["name"]) and
                      same_figures(r, p)), None)
        if parent is not None:
            dropped.append((r, f"same figures as {parent['name']} (within 1 %)"))
        elif older is not None:
            dropped.append((r, f"re-release of the {older['release'][:4]} {older['name']} with the same figures"))
        else:
            kept.append(r)
    return kept, dropped


def apply_corrections(rows):
    by_name = {r["name"]: r for r in rows}
    applied = defaultdict(list)
    for name, column, old, new, reason in CORRECTIONS:
        r = by_name.get(name)
        if r is None:
            sys.exit(f"correction for '{name}': row not selected")
        if r[column] != old:
            sys.exit(f"correction for '{name}' {column}: source now says {r[column]!r}, expected {old!r}; re-review")
        r[column] = new
        applied[name].append((column, old, new, reason))
    return applied


def match_prices(rows, prices, report):
    """Launch price per spec row: same normalised name (or the family name for a memory variant), same
    shader count, and the bandwidth within 3 % where that settles it. When several spec rows claim one
    price row, an exact-name match with agreeing bandwidth wins over a family match; ties get no price."""
    by_key = defaultdict(list)
    for p in prices:
        if p["Model"].strip():
            by_key[norm(p["Model"])].append(p)
    chosen = {}  # spec name -> (price row, strength)
    for r in rows:
        if r["name"] in PRICE_OVERRIDES:
            continue
        key = norm(r["name"])
        exact = by_key.get(key, [])
        candidates = exact or by_key.get(base_name(key), [])
        if not candidates:
            continue
        same_cores = [p for p in candidates if num(p["Pixel/unified shader count"]) == float(r["shaders"])]
        if not same_cores:
            report.append(f"price: '{r['name']}' matches '{candidates[0]['Model']}' by name but not by shader count")
            continue
        bw = float(r["bw"])
        same_bw = [p for p in same_cores if num(p["Memory Bandwidth (GB/s)"]) is not None and
                   abs(num(p["Memory Bandwidth (GB/s)"]) - bw) <= 0.03 * bw]
        pool = same_bw or same_cores
        if len({p["Release Price (USD)"] for p in pool}) != 1:
            report.append(f"price: '{r['name']}' ambiguous between {len(pool)} price rows; left empty")
            continue
        chosen[r["name"]] = (pool[0], int(bool(exact)) + int(bool(same_bw)))
    claims = defaultdict(list)
    for name, (p, strength) in chosen.items():
        claims[(p["Model"], p["Launch"], p["Release Price (USD)"])].append((strength, name))
    for claimants in claims.values():
        if len(claimants) < 2:
            continue
        claimants.sort(reverse=True)
        winner = claimants[0][1] if claimants[0][0] > claimants[1][0] else None
        for _, name in claimants:
            if name != winner:
                del chosen[name]
        report.append(f"price: one price row claimed by {[n for _, n in claimants]}; given to {winner}")
    chosen = {name: p for name, (p, _) in chosen.items()}
    for name, (target, _reason) in PRICE_OVERRIDES.items():
        if target is None:
            continue
        model, tag = target
        hits = [p for p in prices if norm(p["Model"]) == norm(model) and (p["Launch"].startswith(tag) or
                                                                          p["Release Price (USD)"] == tag)]
        if len(hits) != 1:
            sys.exit(f"price override for '{name}': {len(hits)} rows match {target}")
        chosen[name] = hits[0]
    return chosen


def price_tag(p):
    return f"{PRICE_SOURCE}: {p['Model'].strip() or 'unnamed ' + p['Vendor'] + ' row'} ({p['Launch'][:10]})"


def fp32_mismatch(shaders, clock_mhz, gflops):
    """|FP32 - 2 x cores x clock| / FP32 beyond the tolerance: the rule volperf's test recomputes."""
    return abs(gflops - 2.0 * shaders * clock_mhz / 1000.0) / gflops > FP32_TOLERANCE


# Output column and display scale of each source column a correction can touch.
SOURCE_COLUMNS = {"shaders": ("stream_processors", 1), "boost": ("boost_clock_mhz", 1), "bw": ("bandwidth_gbs", 1),
                  "fp32": ("fp32_gflops", 1000), "mem": ("vram_gb", 1), "release": ("release_date", None)}


def describe_correction(column, old, new, reason):
    name, scale = SOURCE_COLUMNS[column]
    shown = (lambda v: v) if scale is None else (lambda v: fmt(float(v) * scale, 2))
    return f"{name} corrected from {shown(old)} to {shown(new)}: {reason}"


def arch_notes(arch):
    """Why a figure departs from the plain rule, where the architecture explains it."""
    if arch in ("RDNA 3.0", "RDNA 3.5", "RDNA 4.0"):
        return ["dual_issue"], "vendor FP32 counts RDNA 3/4 dual issue (4 FLOPs per stream processor and clock)"
    if arch in ("CDNA 2.0", "CDNA 3.0", "CDNA 4.0"):
        return ["packed_fp32"], "FP32 is 2 x cores x clock; packed FP32 doubles it (clpeak reaches ~1.7x on a MI250X die)"
    return [], ""


MULTI = {
    "Radeon Instinct MI250": "two dies; OpenCL shows two devices with half of each figure",
    "Radeon Instinct MI250X": "two dies; OpenCL shows two devices with half of each figure",
    "Data Center GPU Max 1550": "two stacks; may appear as two devices with half of each figure",
    "Data Center GPU Max 1350": "two stacks; may appear as two devices with half of each figure",
    "A16 PCIe": "board with four GPUs; figures are per GPU",
    "Data Center GPU Flex 140": "board with two GPUs; figures are per GPU",
}


def build_rows(rows, prices_chosen, corrections, bw_report):
    out = []
    for r in rows:
        vendor = VENDORS[r["vendor"]]
        shaders, boost = int(float(r["shaders"])), float(r["boost"])
        bw, gflops, vram = float(r["bw"]), float(r["fp32"]) * 1000.0, float(r["mem"])
        flags, notes = arch_notes(r["arch"])
        notes = [notes] if notes else []
        spec_source = f"{SPEC_SOURCE}: {r['key']}"
        p = prices_chosen.get(r["name"])
        if p is not None:
            wiki_bw = num(p["Memory Bandwidth (GB/s)"])
            if wiki_bw is not None and abs(wiki_bw - bw) > 0.03 * bw:
                bw_report.append(f"bandwidth: '{r['name']}' spec {bw} vs Wikipedia {wiki_bw} GB/s (kept spec)")
                flags.append("bandwidth_disputed")
                notes.append(f"{PRICE_FILE} (Wikipedia) gives {fmt(wiki_bw)} GB/s; kept {fmt(bw)} GB/s of the spec "
                             f"source until a data sheet settles it")
            if wiki_bw is not None and bw >= 1000 and wiki_bw != bw and abs(wiki_bw - bw) <= 0.015 * bw:
                notes.append(f"bandwidth {fmt(wiki_bw)} GB/s from {PRICE_SOURCE} (spec source rounds to 3 digits: "
                             f"{fmt(bw)})")
                spec_source += f"; bandwidth_gbs from {PRICE_SOURCE}"
                bw = wiki_bw
        for column, old, new, reason in corrections.get(r["name"], []):
            flags.append("corrected")
            notes.append(describe_correction(column, old, new, reason))
        if r["name"] in corrections:
            fixed = dict.fromkeys(SOURCE_COLUMNS[c][0] for c, *_ in corrections[r["name"]])
            spec_source += f"; corrected {', '.join(fixed)} (see notes)"
        if r["name"] in PRICE_OVERRIDES:
            notes.append(f"price_usd: {PRICE_OVERRIDES[r['name']][1]}")
        if r["name"] in MULTI:
            flags.append("multi_gpu")
            notes.append(MULTI[r["name"]])
        if fp32_mismatch(shaders, boost, gflops):
            flags.insert(0, "fp32_mismatch")
        if r["release"].endswith("-01-01"):
            flags.append("date_approximate")
        out.append({
            "vendor": vendor, "name": r["name"], "architecture": r["arch"], "segment": segment_of(vendor, r["name"]),
            "stream_processors": str(shaders), "boost_clock_mhz": fmt(boost), "bandwidth_gbs": fmt(bw, 2),
            "fp32_gflops": fmt(gflops), "vram_gb": fmt(vram, 2),
            "price_usd": fmt(num(p["Release Price (USD)"])) if p else "", "release_date": r["release"],
            "spec_source": spec_source, "price_source": price_tag(p) if p else "",
            "flags": ";".join(dict.fromkeys(flags)), "notes": "; ".join(n for n in notes if n),
        })
    missing = [o["name"] for o in out if o["segment"] is None]
    if missing:
        sys.exit(f"selected rows fit no segment (extend segment_of or exclude them): {missing}")
    return out


# The thesis's Table 4.6 names -> catalog-specs.csv keys for the boost clock and release date; the HD 7950
# of the thesis is the Tahiti PRO2 "Boost" card (3315.2 GFLOPS = 2 x 1792 x 925 MHz).
THESIS_SPEC_KEYS = {"Radeon HD 7950": "radeon hd 7950 boost"}
THESIS_PRICE_MODELS = {"Radeon HD 7950": "Radeon HD 7950 Boost (Tahiti Pro2)"}
THESIS_NOTES = {
    "Radeon R9 290": "not in catalog-specs.csv: boost clock 947 MHz derived from the unnamed Wikipedia row of "
                     "2013-11-05 (4848.6 GFLOPS / (2 x 2560)); that row and the GFLOPS imply 2560 stream "
                     "processors, the thesis's 2816 is the R9 290X count",
    "Quadro 6000": "Fermi shaders run at twice the listed core clock (hot clock); catalog-specs.csv lists 6 GB",
    "GeForce GTX 560 Ti": "Fermi shaders run at twice the listed core clock (hot clock); the thesis's 152 GB/s "
                          "and 1.28 GB are the 448-core variant's, its 384 cores and GFLOPS the original's",
}


def build_thesis(thesis, specs, prices):
    by_key = {r["key"]: r for r in specs}
    out = []
    for t in thesis:
        name = t["name"]
        spec = by_key.get(THESIS_SPEC_KEYS.get(name, name.lower()))
        sp, gflops = int(t["stream_processors"]), float(t["gflops"])
        if spec is not None:
            boost, date = float(spec["boost"]), spec["release"]
            spec_source = f"{THESIS_FILE}: id {t['id']}; boost_clock_mhz, release_date from {SPEC_SOURCE}: {spec['key']}"
        else:
            p = next(p for p in prices if p["Vendor"] == "AMD" and not p["Model"].strip() and p["Launch"].startswith(
                "2013-11-05"))
            boost = round(float(p["Single-precision GFLOPS"]) / (2 * float(p["Pixel/unified shader count"])) * 1000)
            date = p["Launch"][:10]
            spec_source = f"{THESIS_FILE}: id {t['id']}; boost_clock_mhz, release_date from {PRICE_SOURCE}"
        model = THESIS_PRICE_MODELS.get(name)
        p = next((p for p in prices if model and p["Model"] == model), None)
        if name == "Radeon R9 290":
            p = next(p for p in prices if not p["Model"].strip() and p["Launch"].startswith("2013-11-05"))
        flags = ["thesis"]
        if fp32_mismatch(sp, boost, gflops):
            flags.insert(0, "fp32_mismatch")
        out.append({
            "vendor": t["vendor"], "name": name, "architecture": t["architecture"],
            "segment": segment_of(t["vendor"], name) or "desktop", "stream_processors": str(sp),
            "boost_clock_mhz": fmt(boost), "bandwidth_gbs": fmt(float(t["bandwidth_gbs"]), 2), "fp32_gflops": fmt(gflops),
            "vram_gb": fmt(float(t["vram_gb"]), 2), "price_usd": fmt(num(p["Release Price (USD)"])) if p else "",
            "release_date": date, "spec_source": spec_source, "price_source": price_tag(p) if p else "",
            "flags": ";".join(flags), "notes": THESIS_NOTES.get(name, ""),
        })
    return out


def write_csv(path, rows, columns):
    with open(path, "w", newline="", encoding="utf-8") as f:
        w = csv.DictWriter(f, fieldnames=columns, lineterminator="\n")
        w.writeheader()
        w.writerows(rows)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("source", help="folder with catalog-specs.csv, release-prices.csv, thesis-table-4.6.csv")
    ap.add_argument("--out", default=os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "db", "catalog"))
    ap.add_argument("--check", action="store_true", help="report only; write nothing")
    a = ap.parse_args()
    specs = read_csv(os.path.join(a.source, SPEC_FILE))
    prices = read_csv(os.path.join(a.source, PRICE_FILE))
    thesis = read_csv(os.path.join(a.source, THESIS_FILE))

    rows, excluded = select(specs)
    rows, duplicates = drop_duplicates(rows, specs)
    excluded += duplicates
    corrections = apply_corrections(rows)
    report = []
    chosen = match_prices(rows, prices, report)
    catalog = build_rows(rows, chosen, corrections, report)
    catalog.sort(key=lambda o: (o["vendor"], o["release_date"], o["name"]))
    thesis_rows = build_thesis(thesis, specs, prices)

    print(f"selected {len(catalog)} of {len(specs)} source rows; excluded {len(excluded)} in-window rows")
    for vendor, n in sorted(Counter(o["vendor"] for o in catalog).items()):
        print(f"  {vendor:7s} {n:4d}")
    for seg, n in sorted(Counter(o["segment"] for o in catalog).items()):
        print(f"  {seg:12s} {n:4d}")
    print(f"priced {sum(1 for o in catalog if o['price_usd'])}, flagged fp32_mismatch "
          f"{sum(1 for o in catalog if 'fp32_mismatch' in o['flags'])}")
    for reason, n in Counter(why if not why.startswith("same figures") else "same figures as another row"
                             for _, why in excluded).most_common():
        print(f"  excluded {n:4d}  {reason}")
    for line in report:
        print(line)
    if a.check:
        return
    os.makedirs(os.path.join(a.out, "log"), exist_ok=True)
    write_csv(os.path.join(a.out, "gpus.csv"), catalog, COLUMNS)
    write_csv(os.path.join(a.out, "thesis-gpus.csv"), thesis_rows, COLUMNS)
    excluded_rows = sorted(({"vendor": VENDORS[r["vendor"]], "name": r["name"], "release_date": r["release"],
                             "reason": why} for r, why in excluded), key=lambda e: (e["vendor"], e["name"]))
    write_csv(os.path.join(a.out, "log", "excluded.csv"), excluded_rows, ["vendor", "name", "release_date", "reason"])
    print(f"wrote {os.path.normpath(a.out)}/gpus.csv, thesis-gpus.csv, log/excluded.csv")


if __name__ == "__main__":
    main()
