#!/usr/bin/env python3
"""gen_schematic — writes the cathlab controller board schematic (KiCad 9) from this description.

usage: gen_schematic.py [OUT_DIR]      (default: the hw-schematics folder beside this script)

writes OUT_DIR/cathlab-controller.kicad_sch and OUT_DIR/cathlab.kicad_sym. Both are committed; the
build only reads them (ERC, netlist, PDF, BOM). The test `hw_schematic_generated` regenerates
into a temporary folder and fails if the committed files are stale.

design note
-----------
The board: USB-C (5 V, 500 mA polyfuse) -> CP2102N USB-UART bridge (bus powered, own 3.45 V VDD)
-> USART1 of an STM32F411CEU6 (UFQFPN48, 25 MHz HSE, 100 MHz core) powered by a 3.3 V LDO.
Two 5-pin encoder ports (5 V supply through a 300 mA polyfuse, A/B/Z) reach the MCU's timer
inputs through 2.2 k pull-ups to the encoder supply (open-collector encoders), 1 k series
resistors + 100 pF (RC = 100 ns: passes > 1 MHz count rates, stops ESD edges), a TVS per line,
and a 74LVC3G17 Schmitt buffer on 3.3 V whose inputs tolerate 5.5 V - the level shift from 5 V
encoders, and clean edges for the timer's quadrature decoder. Two foot-pedal ports (switch to
ground) go through TVS + 1 k + 10 k pull-up to 3.3 V + 10 nF (RC = 10 us against contact
chatter spikes; the firmware debounces). Status LED, power LED, reset and BOOT0 buttons (BOOT0
+ reset starts the ROM bootloader on USART1, so the board can be flashed through the same USB
port with stm32flash), 10-pin Cortex SWD header.

MCU pin use is in MCU_PINS below; the firmware's pin map (firmware/boards/<board>/) must agree
with it, which tests/hw/check_netlist.py checks on the exported netlist.
"""

from __future__ import annotations

import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from kisch import Sheet, Symbol, Pin, ic, two_pin, rect, poly, circle  # noqa: E402

PROJECT = "cathlab-controller"

# ---- MCU pin use (STM32F411CEU6, UFQFPN48). net name per GPIO; absent = unused (NC flag).
MCU_PINS = {
    "PA15": "ENC_INS_A",      # TIM2_CH1 (AF1)  insertion encoder A
    "PB3": "ENC_INS_B",       # TIM2_CH2 (AF1)  insertion encoder B
    "PB0": "ENC_INS_Z",       # EXTI0           insertion index
    "PA0": "ENC_TW_A",        # TIM5_CH1 (AF2)  twist encoder A
    "PA1": "ENC_TW_B",        # TIM5_CH2 (AF2)  twist encoder B
    "PB1": "ENC_TW_Z",        # EXTI1           twist index
    "PA9": "UART_TX",         # USART1_TX (AF7) -> bridge RXD
    "PA10": "UART_RX",        # USART1_RX (AF7) <- bridge TXD
    "PB12": "PEDAL_FLUORO",   # pedal 1, active low
    "PB13": "PEDAL_CONTRAST",  # pedal 2, active low
    "PC13": "LED_STATUS",     # status led, active low (sinks from 3.3 V)
    "PA13": "SWDIO",
    "PA14": "SWCLK",
}
LED_ACTIVE_LOW = True

# ---- footprints (KiCad standard library names; the libraries are not needed for ERC/netlist)
FP_R = "Resistor_SMD:R_0603_1608Metric"
FP_C = "Capacitor_SMD:C_0603_1608Metric"
FP_C0805 = "Capacitor_SMD:C_0805_2012Metric"
FP_LED = "LED_SMD:LED_0603_1608Metric"
FP_TVS = "Diode_SMD:D_SOD-323"
FP_FUSE = "Fuse:Fuse_1812_4532Metric"
FP_FB = "Inductor_SMD:L_0603_1608Metric"
FP_SW = "Button_Switch_SMD:SW_SPST_TL3342"


def mpn(manufacturer: str, part: str, alt: str = "") -> dict:
    d = {"Manufacturer": manufacturer, "MPN": part}
    if alt:
        d["Alternative"] = alt
    return d


# ---- symbols -------------------------------------------------------------------------------

def sym_stm32f411ceu6() -> Symbol:
    pw, bd, ps = "power_in", "bidirectional", "passive"
    top = [("1", "VBAT", pw), ("24", "VDD", pw), ("36", "VDD", pw), ("48", "VDD", pw), None, ("9", "VDDA/VREF+", pw)]
    bottom = [("23", "VSS", pw), ("35", "VSS", pw), ("47", "VSS", pw), ("49", "EP", pw), None, ("8", "VSSA/VREF-", pw)]
    left = [None, None, None, None, ("22", "VCAP_1", ps), None,
            ("7", "NRST", bd), ("44", "BOOT0", "input"), None,
            ("5", "PH0-OSC_IN", ps), ("6", "PH1-OSC_OUT", ps), None,
            ("3", "PC14-OSC32_IN", bd), ("4", "PC15-OSC32_OUT", bd)]
    pa = [("10", "PA0"), ("11", "PA1"), ("12", "PA2"), ("13", "PA3"), ("14", "PA4"), ("15", "PA5"),
          ("16", "PA6"), ("17", "PA7"), ("29", "PA8"), ("30", "PA9"), ("31", "PA10"), ("32", "PA11"),
          ("33", "PA12"), ("34", "PA13"), ("37", "PA14"), ("38", "PA15")]
    pb = [("18", "PB0"), ("19", "PB1"), ("20", "PB2"), ("39", "PB3"), ("40", "PB4"), ("41", "PB5"),
          ("42", "PB6"), ("43", "PB7"), ("45", "PB8"), ("46", "PB9"), ("21", "PB10"), ("25", "PB12"),
          ("26", "PB13"), ("27", "PB14"), ("28", "PB15")]
    right = [None, None, None, None] + [(n, m, bd) for n, m in pa] + [None] + [(n, m, bd) for n, m in pb] + \
        [None, ("2", "PC13", bd)]
    return ic("STM32F411CEU6", "U", left, right, "ARM Cortex-M4 MCU, 512 KB flash, 128 KB RAM, 100 MHz, UFQFPN48",
              top=top, bottom=bottom, width=30.48)


def sym_cp2102n() -> Symbol:
    left = [None, None, None, ("8", "VBUS", "input"), None, ("9", "RSTb", "bidirectional"), None,
            ("3", "D+", "bidirectional"), ("4", "D-", "bidirectional")]
    top = [("7", "VREGIN", "power_in"), None, None, None, ("6", "VDD", "power_out"), ("5", "VIO", "power_in")]
    bottom = [("2", "GND", "power_in"), ("25", "EP", "power_in")]
    right = [None, None, None, ("21", "TXD", "output"), ("20", "RXD", "input"), ("19", "RTS", "output"),
             ("18", "CTS", "input"), ("23", "DTR", "output"), ("22", "DSR", "input"), ("24", "DCD", "input"),
             ("1", "RI/CLK", "input"), None, ("14", "GPIO.0/TXT", "bidirectional"),
             ("13", "GPIO.1/RXT", "bidirectional"), ("12", "GPIO.2/RS485", "bidirectional"),
             ("11", "GPIO.3/WAKEUP", "bidirectional"), None, ("17", "SUSPEND", "output"),
             ("15", "SUSPENDb", "output"), ("10", "NC", "no_connect"), ("16", "NC", "no_connect")]
    return ic("CP2102N-A02-GQFN24", "U", left, right, "USB 2.0 full-speed to UART bridge, 3 Mbaud, QFN24",
              top=top, bottom=bottom, width=25.4)


def sym_usb_c() -> Symbol:
    p = "passive"
    right = [None, None, ("A5", "CC1", p), ("B5", "CC2", p), None,
             ("A6", "D+", p), ("B6", "D+", p), ("A7", "D-", p), ("B7", "D-", p), None,
             ("A8", "SBU1", p), ("B8", "SBU2", p), None, ("S1", "SHIELD", p), None, None]
    top = [("A4", "VBUS", p), ("A9", "VBUS", p), ("B4", "VBUS", p), ("B9", "VBUS", p)]
    bottom = [("A1", "GND", p), ("A12", "GND", p), ("B1", "GND", p), ("B12", "GND", p)]
    return ic("USB_C_Receptacle_USB2.0_16P", "J", [], right, "USB 2.0 type-C receptacle, 16 pins",
              top=top, bottom=bottom, width=15.24)


def sym_usblc6() -> Symbol:
    p = "passive"
    return ic("USBLC6-2SC6", "U", [None, ("1", "I/O1", p), ("3", "I/O2", p), None],
              [None, ("6", "I/O1", p), ("4", "I/O2", p), None],
              "2-line ESD protection for high-speed lines, SOT-23-6", top=[("5", "VBUS", p)],
              bottom=[("2", "GND", p)], width=12.7)


def sym_ldo() -> Symbol:
    return ic("AP2112K-3.3", "U", [None, None, None], [None, ("4", "NC", "no_connect"), None],
              "600 mA 3.3 V LDO regulator, SOT-23-5",
              top=[("1", "VIN", "power_in"), ("3", "EN", "input"), None, ("5", "VOUT", "power_out")],
              bottom=[("2", "GND", "power_in")], width=15.24)


def sym_lvc3g17() -> Symbol:
    return ic("74LVC3G17", "U", [None, ("1", "1A", "input"), ("3", "2A", "input"), ("6", "3A", "input"), None],
              [None, ("7", "1Y", "output"), ("5", "2Y", "output"), ("2", "3Y", "output"), None],
              "triple Schmitt-trigger buffer, 5 V tolerant inputs, VSSOP-8",
              top=[("8", "VCC", "power_in")], bottom=[("4", "GND", "power_in")], width=12.7)


def sym_crystal_4pin() -> Symbol:
    p = "passive"
    s = ic("Crystal_GND24", "Y", [("1", "1", p)], [("3", "3", p)], "crystal, 4-pad SMD, pads 2 and 4 to case",
           bottom=[("2", "2", p), ("4", "4", p)], width=7.62)
    s.show_pin_names = False
    return s


def sym_conn(name: str, signals: list[str], description: str, top=None, bottom=None) -> Symbol:
    """a connector: signal pins on the right; supply pins (number, name) on top / bottom."""
    p = "passive"
    return ic(name, "J", [], [None] + [(n, nm, p) for n, nm in signals] + [None], description,
              top=[(n, nm, p) for n, nm in (top or [])], bottom=[(n, nm, p) for n, nm in (bottom or [])],
              width=10.16)


def sym_swd() -> Symbol:
    p = "passive"
    left = [None, None, ("7", "KEY", p), ("8", "NC/TDI", p), None, None, None]
    right = [None, None, ("2", "SWDIO", p), ("4", "SWCLK", p), ("6", "SWO", p), ("10", "nRESET", p), None, None]
    return ic("Conn_ARM_SWD_2x05_1.27mm", "J", left, right, "10-pin Cortex debug connector, 1.27 mm pitch",
              top=[("1", "VTref", p)], bottom=[("3", "GND", p), ("5", "GND", p), ("9", "GNDDetect", p)],
              width=15.24)


def sym_r() -> Symbol:
    return two_pin("R", "R", [rect(-1.016, 2.54, 1.016, -2.54, "none")], "resistor")


def sym_c() -> Symbol:
    return two_pin("C", "C", [poly([(-2.032, 0.762), (2.032, 0.762)], 0.508),
                              poly([(-2.032, -0.762), (2.032, -0.762)], 0.508),
                              poly([(0, 2.54), (0, 0.762)]), poly([(0, -0.762), (0, -2.54)])], "capacitor")


def sym_fb() -> Symbol:
    return two_pin("FerriteBead", "FB", [rect(-1.27, 2.032, 1.27, -2.032, "outline")], "ferrite bead")


def sym_fuse() -> Symbol:
    return two_pin("Polyfuse", "F", [rect(-0.762, 2.54, 0.762, -2.54, "none"),
                                     poly([(-1.524, -2.54), (-1.524, -1.524), (1.524, 1.524), (1.524, 2.54)])],
                   "resettable PTC fuse")


def sym_led() -> Symbol:
    # pin 1 = cathode (bottom), pin 2 = anode (top): current flows downwards
    g = [poly([(-1.27, -1.27), (1.27, -1.27)]), poly([(-1.27, 1.27), (1.27, 1.27), (0, -1.27), (-1.27, 1.27)]),
         poly([(1.778, 0.254), (2.794, -0.762)], 0.1524), poly([(1.778, 1.27), (2.794, 0.254)], 0.1524)]
    return two_pin("LED", "D", g, "light emitting diode", names=("A", "K"), numbers=("2", "1"))


def sym_tvs() -> Symbol:
    g = [poly([(-1.27, 1.27), (1.27, 1.27), (0, 0), (-1.27, 1.27)]),
         poly([(-1.27, -1.27), (1.27, -1.27), (0, 0), (-1.27, -1.27)]),
         poly([(-1.778, 0.508), (-1.27, 0), (1.27, 0), (1.778, -0.508)])]
    return two_pin("TVS_Bidir", "D", g, "bidirectional TVS diode")


def sym_sw() -> Symbol:
    g = [circle(0, 2.032, 0.508), circle(0, -2.032, 0.508), poly([(0.508, -1.778), (1.524, 2.032)]),
         poly([(0, 2.54), (0, 2.54)])]
    return two_pin("SW_Push", "SW", g, "push button, normally open")


# ---- the board -----------------------------------------------------------------------------

def build() -> Sheet:
    s = Sheet(PROJECT, "cathlab trainer box - controller board", paper="A2")
    for net in ("VBUS", "+5V", "+3V3", "+3V3A", "+VDD_BR", "+5V_ENC"):
        s.power(net)
    s.power("GND", ground=True)

    R, C, FB, F, LED, TVS, SW = sym_r(), sym_c(), sym_fb(), sym_fuse(), sym_led(), sym_tvs(), sym_sw()
    ref_n: dict[str, int] = {}

    def ref(prefix: str) -> str:
        ref_n[prefix] = ref_n.get(prefix, 0) + 1
        return f"{prefix}{ref_n[prefix]}"

    def res(x, y, a, b, value, part, **kw):
        return s.add(ref("R"), R, x, y, {"1": a, "2": b}, value, FP_R,
                     **mpn("Yageo", part, "any 0603 1 % thick film"), **kw)

    def cap(x, y, a, b, value, part, fp=FP_C, alt="any 0603 X7R/X5R of the same rating"):
        return s.add(ref("C"), C, x, y, {"1": a, "2": b}, value, fp, **mpn("Murata", part, alt))

    C100N = ("100n", "GRM188R71C104KA01D")

    # ---------------- USB input, protection, 3.3 V supply (top left)
    s.text("USB-C input, ESD, polyfuse, 3.3 V LDO", 15.24, 20.32, 3)
    s.add("J1", sym_usb_c(), 30.48, 76.2,
          {"A4": "VBUS", "A9": "VBUS", "B4": "VBUS", "B9": "VBUS", "A5": "USB_CC1", "B5": "USB_CC2",
           "A6": "USB_DP", "B6": "USB_DP", "A7": "USB_DM", "B7": "USB_DM", "A8": None, "B8": None,
           "A1": "GND", "A12": "GND", "B1": "GND", "B12": "GND", "S1": "USB_SHIELD"},
          "USB-C", "Connector_USB:USB_C_Receptacle_GCT_USB4105-xx-A_16P_TopMnt_Horizontal",
          **mpn("GCT", "USB4105-GF-A", "Korean Hroparts TYPE-C-31-M-12 (same 16P footprint family)"),
          Role="usb")
    s.add("U3", sym_usblc6(), 88.9, 50.8,
          {"1": "USB_DP", "3": "USB_DM", "6": "USB_DP", "4": "USB_DM", "5": "VBUS", "2": "GND"},
          footprint="Package_TO_SOT_SMD:SOT-23-6",
          **mpn("STMicroelectronics", "USBLC6-2SC6", "USBLC6-2P6 (SOT-666), Nexperia PRTR5V0U2X (SOT-143B, other pinout)"))
    s.add("U4", sym_ldo(), 144.78, 50.8, {"1": "+5V", "3": "+5V", "5": "+3V3", "4": None, "2": "GND"},
          footprint="Package_TO_SOT_SMD:SOT-23-5",
          **mpn("Diodes Inc.", "AP2112K-3.3TRG1", "TI TLV75533PDBVR, Microchip MIC5504-3.3YM5 (same SOT-23-5 pinout)"))
    y = 111.76
    s.add(ref("F"), F, 63.5, y, {"1": "VBUS", "2": "+5V"}, "500mA", FP_FUSE,
          **mpn("Bourns", "MF-MSMF050-2", "Littelfuse 1812L050PR"))
    res(73.66, y, "USB_CC1", "GND", "5.1k", "RC0603FR-075K1L")
    res(81.28, y, "USB_CC2", "GND", "5.1k", "RC0603FR-075K1L")
    res(88.9, y, "USB_SHIELD", "GND", "1M", "RC0603FR-071ML")
    cap(96.52, y, "USB_SHIELD", "GND", "4.7n 50V", "GRM188R71H472KA01D")
    cap(106.68, y, "+5V", "GND", "10u", "GRM21BR61A106KE19L", FP_C0805, "any 0805 X5R 10 V")
    cap(114.3, y, "+5V", "GND", "1u", "GRM188R61E105KA12D")
    cap(124.46, y, "+3V3", "GND", "10u", "GRM21BR61A106KE19L", FP_C0805, "any 0805 X5R 10 V")
    cap(132.08, y, "+3V3", "GND", *C100N)
    res(142.24, y, "+3V3", "LED_PWR", "1k", "RC0603FR-071KL")
    s.add(ref("D"), LED, 149.86, y, {"2": "LED_PWR", "1": "GND"}, "red", FP_LED,
          **mpn("Kingbright", "APT1608EC", "Wurth 150060RS75000"))
    # supplies fed through passive parts (connector, polyfuse) need a flag for ERC
    s.flag("VBUS", 160.02, 96.52)
    s.flag("+5V", 172.72, 96.52)
    s.flag("GND", 185.42, 96.52)

    # ---------------- USB-UART bridge (top middle)
    s.text("USB-UART bridge (bus powered, VIO = own 3.45 V VDD; UART crossed to USART1)", 200.66, 20.32, 3)
    s.add("U2", sym_cp2102n(), 236.22, 63.5,
          {"8": "BR_VBUS_SENSE", "7": "+5V", "6": "+VDD_BR", "5": "+VDD_BR", "9": "BR_RSTN",
           "3": "USB_DP", "4": "USB_DM", "2": "GND", "25": "GND",
           "21": "UART_RX", "20": "UART_TX", "19": None, "18": None, "23": None, "22": None, "24": None, "1": None,
           "14": None, "13": None, "12": None, "11": None, "17": None, "15": None, "10": None, "16": None},
          footprint="Package_DFN_QFN:QFN-24-1EP_4x4mm_P0.5mm_EP2.6x2.6mm",
          **mpn("Silicon Labs", "CP2102N-A02-GQFN24", "FTDI FT231XQ-R (QFN-20, needs a board revision)"),
          Role="usb-uart")
    y = 124.46
    cap(200.66, y, "+5V", "GND", "1u", "GRM188R61E105KA12D")
    cap(210.82, y, "+5V", "GND", *C100N)
    cap(223.52, y, "+VDD_BR", "GND", "1u", "GRM188R61E105KA12D")
    cap(236.22, y, "+VDD_BR", "GND", *C100N)
    res(248.92, y, "+VDD_BR", "BR_RSTN", "4.7k", "RC0603FR-074K7L")
    # vbus sense divider: 5 V -> 3.4 V, inside VIO + 0.3 V whatever the power-up order
    res(261.62, y, "VBUS", "BR_VBUS_SENSE", "22.1k", "RC0603FR-0722K1L")
    res(271.78, y, "BR_VBUS_SENSE", "GND", "47.5k", "RC0603FR-0747K5L")

    # ---------------- MCU (bottom left)
    s.text("MCU: STM32F411CEU6, 25 MHz HSE, SWD, reset, BOOT0 (ROM bootloader on USART1)", 15.24, 165.1, 3)
    used = dict(MCU_PINS)
    mcu = sym_stm32f411ceu6()
    nets = {}
    for p in mcu.pins:
        if p.name.startswith("P") and p.name[1] in "ABC" and p.name[2:3].isdigit() and not p.name.startswith("PH"):
            nets[p.number] = used.pop(p.name.split("-")[0], None)
    if used:
        raise SystemExit(f"MCU_PINS names pins the package lacks: {sorted(used)}")
    nets.update({"1": "+3V3", "24": "+3V3", "36": "+3V3", "48": "+3V3", "9": "+3V3A", "22": "VCAP1",
                 "7": "NRST", "44": "BOOT0", "5": "HSE_IN", "6": "HSE_OUT", "3": None, "4": None,
                 "23": "GND", "35": "GND", "47": "GND", "8": "GND", "49": "GND"})
    s.add("U1", mcu, 116.84, 248.92, nets, footprint="Package_DFN_QFN:QFN-48-1EP_7x7mm_P0.5mm_EP5.6x5.6mm",
          **mpn("STMicroelectronics", "STM32F411CEU6", "STM32F411CEU6TR (reel); STM32F401CCU6 (pin compatible, 84 MHz max: firmware clocks must change)"),
          Role="mcu")
    y = 330.2
    x = 30.48
    for val in (C100N, C100N, C100N, C100N, ("4.7u", "GRM188R61A475KE15D")):
        cap(x, y, "+3V3", "GND", *val)
        x += 10.16
    cap(x, y, "VCAP1", "GND", "4.7u", "GRM188R61A475KE15D", alt="X5R/X7R, ESR < 1 ohm (DS10314)")
    x += 15.24
    s.add(ref("FB"), FB, x, y, {"1": "+3V3", "2": "+3V3A"}, "220R@100MHz", FP_FB,
          **mpn("Murata", "BLM18PG221SN1D", "TDK MPZ1608S221ATA00"))
    x += 17.78
    cap(x, y, "+3V3A", "GND", "1u", "GRM188R61E105KA12D")
    x += 10.16
    cap(x, y, "+3V3A", "GND", *C100N)
    x += 15.24
    s.flag("+3V3A", x, y - 10.16)
    # hse: CL = 18 pF crystal, C1 = C2 = 2 (CL - Cstray ~ 5 pF) = 26 -> 27 pF (AN2867)
    y2 = 373.38
    s.add("Y1", sym_crystal_4pin(), 40.64, y2, {"1": "HSE_IN", "3": "HSE_OUT", "2": "GND", "4": "GND"},
          "25MHz", "Crystal:Crystal_SMD_3225-4Pin_3.2x2.5mm",
          **mpn("Abracon", "ABM8-25.000MHZ-B2-T", "Epson FA-238 25 MHz CL 18 pF"), Role="hse")
    cap(66.04, y2, "HSE_IN", "GND", "27p C0G", "GRM1885C1H270JA01D", alt="any 0603 C0G 50 V")
    cap(78.74, y2, "HSE_OUT", "GND", "27p C0G", "GRM1885C1H270JA01D", alt="any 0603 C0G 50 V")
    cap(93.98, y2, "NRST", "GND", *C100N)
    s.add(ref("SW"), SW, 104.14, y2, {"1": "NRST", "2": "GND"}, "RESET", FP_SW,
          **mpn("E-Switch", "TL3342F160QG", "Panasonic EVQ-P7A01P"))
    res(119.38, y2, "BOOT0", "GND", "10k", "RC0603FR-0710KL")
    s.add(ref("SW"), SW, 129.54, y2, {"1": "+3V3", "2": "BOOT0"}, "BOOT0", FP_SW,
          **mpn("E-Switch", "TL3342F160QG", "Panasonic EVQ-P7A01P"))
    # status led: 3.3 V -> led -> 1 k -> PC13 (sink; PC13 may only sink 3 mA, led current 1.3 mA)
    s.add(ref("D"), LED, 144.78, y2, {"2": "+3V3", "1": "LED_STATUS_K"}, "green", FP_LED,
          **mpn("Kingbright", "APT1608SGC", "Wurth 150060GS75000"), Role="led.status")
    res(154.94, y2, "LED_STATUS_K", "LED_STATUS", "1k", "RC0603FR-071KL")
    s.add("J2", sym_swd(), 205.74, 238.76,
          {"1": "+3V3", "3": "GND", "5": "GND", "7": None, "9": "GND",
           "2": "SWDIO", "4": "SWCLK", "6": None, "8": None, "10": "NRST"},
          "SWD", "Connector_PinHeader_1.27mm:PinHeader_2x05_P1.27mm_Vertical_SMD",
          **mpn("Samtec", "FTSH-105-01-L-DV-K", "CNC Tech 3220-10-0300-00"), Role="swd")

    # ---------------- encoders (right)
    s.text("Encoder ports: 5 V supply, pull-ups, TVS, RC, 5 V -> 3.3 V Schmitt buffer", 292.1, 165.1, 3)
    encoder_port("J3", "INS", "insertion", 175.26, s, ref, res, cap, TVS, C100N)
    encoder_port("J4", "TW", "twist", 284.48, s, ref, res, cap, TVS, C100N)
    y = 393.7
    s.add(ref("F"), F, 299.72, y, {"1": "+5V", "2": "+5V_ENC"}, "300mA", FP_FUSE,
          **mpn("Bourns", "MF-MSMF030-2", "any 1812 PTC, I_hold 0.3 A, >= 6 V"))
    cap(312.42, y, "+5V_ENC", "GND", "10u", "GRM21BR61A106KE19L", FP_C0805, "any 0805 X5R 10 V")
    cap(325.12, y, "+5V_ENC", "GND", *C100N)
    s.flag("+5V_ENC", 337.82, y - 10.16)

    # ---------------- pedals (top right)
    s.text("Foot pedals (switch to GND), active low", 429.26, 20.32, 3)
    pedal_port("J5", "FLUORO", 431.8, s, ref, res, cap, TVS)
    pedal_port("J6", "CONTRAST", 502.92, s, ref, res, cap, TVS)
    return s


def encoder_port(jref, tag, role, y0, s, ref, res, cap, TVS, C100N):
    """5-pin encoder port + triple schmitt buffer; y0 is the top of the block."""
    conn = sym_conn("Conn_Encoder_1x05", [("3", "A"), ("4", "B"), ("5", "Z")], "encoder port: +5V, GND, A, B, Z",
                    top=[("1", "+5V")], bottom=[("2", "GND")])
    s.add(jref, conn, 304.8, y0 + 27.94,
          {"1": "+5V_ENC", "2": "GND", "3": f"ENC_{tag}_A_RAW", "4": f"ENC_{tag}_B_RAW", "5": f"ENC_{tag}_Z_RAW"},
          f"ENC_{tag}", "Connector_JST:JST_XH_B5B-XH-A_1x05_P2.50mm_Vertical",
          **mpn("JST", "B5B-XH-A(LF)(SN)", "Molex 22-23-2051 (KK 254, other footprint)"), Role=f"encoder.{role}")
    uref = "U5" if tag == "INS" else "U6"
    s.add(uref, sym_lvc3g17(), 500.38, y0 + 27.94,
          {"1": f"ENC_{tag}_A_F", "3": f"ENC_{tag}_B_F", "6": f"ENC_{tag}_Z_F",
           "7": f"ENC_{tag}_A", "5": f"ENC_{tag}_B", "2": f"ENC_{tag}_Z", "8": "+3V3", "4": "GND"},
          footprint="Package_SO:VSSOP-8_2.3x2mm_P0.5mm",
          **mpn("Nexperia", "74LVC3G17DC,125", "TI SN74LVC3G17DCUR"), Role=f"buffer.{role}")
    x = 340.36
    y = y0 + 27.94
    for ch in ("A", "B", "Z"):
        raw, filt = f"ENC_{tag}_{ch}_RAW", f"ENC_{tag}_{ch}_F"
        s.add(ref("D"), TVS, x, y, {"1": raw, "2": "GND"}, "TVS 5V", FP_TVS,
              **mpn("Nexperia", "PESD5V0S1BA,115", "onsemi ESD5Z5.0T1G (SOD-523)"))
        res(x + 10.16, y, "+5V_ENC", raw, "2.2k", "RC0603FR-072K2L")
        res(x + 20.32, y, raw, filt, "1k", "RC0603FR-071KL")
        cap(x + 30.48, y, filt, "GND", "100p C0G", "GRM1885C1H101JA01D", alt="any 0603 C0G 50 V")
        x += 45.72
    cap(474.98, y0 + 58.42, "+3V3", "GND", *C100N)


def pedal_port(jref, tag, x0, s, ref, res, cap, TVS):
    conn = sym_conn("Conn_Pedal_1x02", [("1", "SIG")], "foot pedal port: switch between SIG and GND",
                    bottom=[("2", "GND")])
    s.add(jref, conn, x0, 45.72, {"1": f"PEDAL_{tag}_RAW", "2": "GND"}, f"PEDAL_{tag}",
          "Connector_JST:JST_XH_B2B-XH-A_1x02_P2.50mm_Vertical",
          **mpn("JST", "B2B-XH-A(LF)(SN)", "Molex 22-23-2021 (KK 254, other footprint)"),
          Role=f"pedal.{tag.lower()}")
    y = 101.6
    x = x0
    s.add(ref("D"), TVS, x, y, {"1": f"PEDAL_{tag}_RAW", "2": "GND"}, "TVS 5V", FP_TVS,
          **mpn("Nexperia", "PESD5V0S1BA,115", "onsemi ESD5Z5.0T1G (SOD-523)"))
    res(x + 10.16, y, f"PEDAL_{tag}_RAW", f"PEDAL_{tag}", "1k", "RC0603FR-071KL")
    res(x + 20.32, y, "+3V3", f"PEDAL_{tag}", "10k", "RC0603FR-0710KL")
    cap(x + 30.48, y, f"PEDAL_{tag}", "GND", "10n", "GRM188R71H103KA01D")


def main(argv: list[str]) -> int:
    here = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    out = argv[1] if len(argv) > 1 else here
    os.makedirs(out, exist_ok=True)
    s = build()
    sch = s.render("2026-12-13", "A", "cathlab", [
        "generated by hw-schematics/tools/gen_schematic.py - edit the generator, not this file",
        "checked against the firmware pin map by tests/hw/check_netlist.py"])
    with open(os.path.join(out, f"{PROJECT}.kicad_sch"), "w", encoding="utf-8") as fh:
        fh.write(sch)
    with open(os.path.join(out, "cathlab.kicad_sym"), "w", encoding="utf-8") as fh:
        fh.write(s.library())
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
