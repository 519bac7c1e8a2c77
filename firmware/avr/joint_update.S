// joint_update.S — Joint::update() on the ATmega2560: the usual tick of a DC joint in assembly.
//
// Joint::update_general() (firmware/core/control/joint.cpp) is the joint's update for every case;
// natively update() is just that. Here update() does the usual tick itself and jumps to
// update_general() for any other, before it has stored anything. The usual tick:
//   - one period since the last (in.dt_us == the nominal period), the joint measured before and
//     no hold pending, the current filter the IIR, primed and filtering (alpha < 1): steady_
//     bit 0, kept by Joint::refresh_steady();
//   - position mode, or torque mode driving on in the direction it already drives (steady_ too);
//   - the position within its limits (no soft stop), a regulated level above 0.
// Its foldback steps (and raises the over-current flag) as update_general()'s does, and only
// while |I| is above its level or the ceiling below the PWM limit (steady_ bit 1 clear); an
// output the ceiling lowers is tracked (Pid::track()'s lines). The PID step is
// Pid::update_periods(sp, meas, 1) with all of its paths: the error beyond its overflow bounds,
// the derivative's 17-bit step and its clamp, the output at a limit (Pid::saturate(), called,
// only for an integrator beyond the limits).
//
// Why: GCC keeps the rare paths' values in registers across the whole C++ update and saves 18 of
// them on every call; this saves 4 and never spills (docs/firmware_control.md, "Cost on the ATmega2560").
// firmware/test/avr/joint_check.cpp holds it to update_general() bit for bit on random ticks,
// configurations and inputs, on the chip; joint_layout.h gives it the fields' offsets.
//
// Registers: r2 zero (r1 holds products between MULs), r13 the flags (bit 6 torque mode, bit 7 a
// foldback ceiling on the stack, until the output), X the input, Z the joint (or its filter, or the
// PID of the mode), the rest scratch.
#include "avr/joint_layout.h"

#define ZR r2
#define FLAGS r13

#define UPDATE _ZN7synhand5Joint6updateERKNS_10JointInputE
#define UPDATE_GENERAL _ZN7synhand5Joint14update_generalERKNS_10JointInputE
#define PID_SATURATE _ZN7synhand3Pid8saturateEl

// p = x · m for a signed x (xl:xh) and the unsigned mantissa m (ml:mh), all four bytes (p0..p3,
// pairs p0:p1 and p2:p3 even); then · 256^k, k the Gain16's byte at Z+g+2. Operands in r16..r23.
.macro MUL_GAIN g, xl, xh, ml, mh, p0, p1, p2, p3
  mul   \xl, \ml
  movw  \p0, r0
  mulsu \xh, \mh
  movw  \p2, r0
  mul   \xl, \mh
  add   \p1, r0
  adc   \p2, r1
  adc   \p3, ZR
  mulsu \xh, \ml
  sbc   \p3, ZR          // the signed product's sign, from C
  add   \p1, r0
  adc   \p2, r1
  adc   \p3, ZR
  clr   r1
  ldd   r0, Z+\g+2
  tst   r0
  breq  3f
  dec   r0
  breq  2f
  movw  \p2, \p0         // k = 2
  clr   \p0
  clr   \p1
  rjmp  3f
2:
  mov   \p3, \p2         // k = 1
  mov   \p2, \p1
  mov   \p1, \p0
  clr   \p0
3:
.endm

// b0..b3 -= the 32-bit field at Z+off (through r0)
.macro SUB32_Z off, b0, b1, b2, b3
  ldd   r0, Z+\off
  sub   \b0, r0
  ldd   r0, Z+\off+1
  sbc   \b1, r0
  ldd   r0, Z+\off+2
  sbc   \b2, r0
  ldd   r0, Z+\off+3
  sbc   \b3, r0
.endm

// r = -r for a 16-bit r (rh in r16..r31)
.macro NEG16 rl, rh
  com   \rh
  neg   \rl
  sbci  \rh, 0xFF
.endm

  .section .text.synhand_joint_update, "ax", @progbits
  .global UPDATE
  .type UPDATE, @function
  // Ahead of the entry, so that the checks below reach it with a branch.
.Lbail_x4:                     // not the usual tick: the general update, from unchanged state;
  sbiw  r26, SYNHAND_IN_ADC    // X (at in.current_adc) back to the input, Z the joint
.Lbail:
  movw  r24, r30
  movw  r22, r26
  pop   r17
  pop   r16
  pop   r13
  pop   r2
  jmp   UPDATE_GENERAL
UPDATE:
  // Checked before anything is saved, so that any other tick costs only these few cycles more.
  movw  r30, r24
  ldd   r18, Z+SYNHAND_J_STEADY   // the state's part of the conditions (Joint::refresh_steady)
  tst   r18
  breq  .Lgeneral
  movw  r26, r22
  adiw  r26, SYNHAND_IN_DT
  ld    r18, X+
  ld    r19, X+                // X: in.current_cap_ma
  ldd   r20, Z+SYNHAND_J_DT_NOM
  ldd   r21, Z+SYNHAND_J_DT_NOM+1
  cp    r18, r20
  cpc   r19, r21
  breq  1f
.Lgeneral:
  jmp   UPDATE_GENERAL
1:
  push  r2
  push  r13
  push  r16
  push  r17
  clr   ZR

  // regulate = min(regulate_capped_ma_, in.current_cap_ma) -> r20:r21, must be > 0
  ld    r18, X+
  ld    r19, X
  ldd   r20, Z+SYNHAND_J_REGULATE_CAPPED
  ldd   r21, Z+SYNHAND_J_REGULATE_CAPPED+1
  cp    r18, r20
  cpc   r19, r21
  brsh  1f
  movw  r20, r18
1:
  sbiw  r26, SYNHAND_IN_CAP + 1 - SYNHAND_IN_ENCODER  // X: in.encoder_count
  cp    r20, r1
  cpc   r21, r1
  breq  .Lbail

  // ---- position: (count - zero_count_) saturated to ±count_lim_, · pos_per_count_q16_ ----
  ld    r22, X+                // X: in.encoder_count (SYNHAND_IN_ENCODER = 0)
  ld    r23, X+
  ld    r24, X+
  ld    r25, X+                // X: in.current_adc (SYNHAND_IN_ADC, next)
  SUB32_Z SYNHAND_J_ZERO_COUNT, r22, r23, r24, r25
  ldd   r18, Z+SYNHAND_J_COUNT_LIM
  ldd   r19, Z+SYNHAND_J_COUNT_LIM+1
  mov   r0, r23
  lsl   r0
  sbc   r0, r0                 // the lower half's sign extension
  cp    r24, r0
  cpc   r25, r0
  brne  .Ldc_wide
  cp    r18, r22
  cpc   r19, r23
  brlt  .Ldc_high
  clr   r24
  clr   r25
  sub   r24, r18
  sbc   r25, r19               // -count_lim_
  cp    r22, r24
  cpc   r23, r25
  brlt  .Ldc_low
.Ldc_done:
  ldd   r18, Z+SYNHAND_J_POS_PER_COUNT
  ldd   r19, Z+SYNHAND_J_POS_PER_COUNT+1
  ldd   r24, Z+SYNHAND_J_POS_PER_COUNT+2
  // bytes 1..3 of the product's low 32 bits (byte 0 takes no sum, so it carries nothing) in
  // r25, r16, r17
  mul   r22, r18
  mov   r25, r1
  mul   r22, r24
  movw  r16, r0
  mul   r23, r19
  add   r16, r0
  adc   r17, r1
  mul   r23, r24
  add   r17, r0
  ldd   r24, Z+SYNHAND_J_POS_PER_COUNT+3
  mul   r22, r24
  add   r17, r0
  mul   r22, r19
  add   r25, r0
  adc   r16, r1
  adc   r17, ZR
  mul   r23, r18
  add   r25, r0
  adc   r16, r1
  adc   r17, ZR
  clr   r1
  sbrs  r23, 7
  rjmp  1f
  sub   r16, r18               // a negative count: the unsigned product less ppc·2^16
  sbc   r17, r19
1:
  lsl   r25                    // + 0x8000: rounded to the nearest 1e-4 rad
  adc   r16, r1
  adc   r17, r1
  ldd   r0, Z+SYNHAND_J_ZERO_FRAC
  add   r16, r0
  ldd   r0, Z+SYNHAND_J_ZERO_FRAC+1
  adc   r17, r0
  brvs  .Lpos_sat
.Lpos_done:
  ldd   r18, Z+SYNHAND_J_POS_MAX
  ldd   r19, Z+SYNHAND_J_POS_MAX+1
  cp    r18, r16
  cpc   r19, r17
  brlt  .Lbail_near
  ldd   r18, Z+SYNHAND_J_POS_MIN
  ldd   r19, Z+SYNHAND_J_POS_MIN+1
  cp    r16, r18
  cpc   r17, r19
  brlt  .Lbail_near
  movw  r24, r16               // pos
  rjmp  .Lfilter

.Lbail_near:
  rjmp  .Lbail_x4

.Ldc_wide:                     // beyond 16 bits: the limit of its sign
  tst   r25
  brmi  1f
.Ldc_high:
  movw  r22, r18
  rjmp  .Ldc_done
1:
  clr   r24
  clr   r25
  sub   r24, r18
  sbc   r25, r19
.Ldc_low:
  movw  r22, r24
  rjmp  .Ldc_done

.Lpos_sat:                     // add_sat16: the limit on the side of the true sum, whose sign
  sbrc  r17, 7                 // the computed one has not
  rjmp  1f
  ldi   r16, 0x00
  ldi   r17, 0x80
  rjmp  .Lpos_done
1:
  ldi   r16, 0xFF
  ldi   r17, 0x7F
  rjmp  .Lpos_done

  // ---- current: the filter's IIR step, then mA ----
.Lfilter:
  subi  r30, lo8(-(SYNHAND_J_FILTER))
  sbci  r31, hi8(-(SYNHAND_J_FILTER))
  ldd   r22, Z+SYNHAND_F_ALPHA
  ld    r18, X+
  ld    r19, X
  cpi   r18, 0
  ldi   r23, 4
  cpc   r19, r23               // adc >= 1024
  brlo  1f
  ldi   r18, 0xFF
  ldi   r19, 0x03
1:
  ldi   r23, 64                // x = adc · 64, Q6
  mul   r19, r23
  mov   r19, r0
  mul   r18, r23
  mov   r18, r0
  add   r19, r1
  ldd   r16, Z+SYNHAND_F_Y
  ldd   r17, Z+SYNHAND_F_Y+1
  sub   r18, r16
  sbc   r19, r17
  brlo  .Lfall
  ldd   r0, Z+SYNHAND_F_ROUND_UP
  add   r18, r0
  adc   r19, ZR
  mul   r18, r22               // y += floor((x - y + round_up) · alpha / 256)
  mov   r23, r1
  mul   r19, r22
  add   r23, r0
  adc   r1, ZR
  add   r16, r23
  adc   r17, r1
  rjmp  .Lfilter_done
.Lfall:
  NEG16 r18, r19               // y - x
  ldd   r0, Z+SYNHAND_F_ROUND_DN
  add   r18, r0
  adc   r19, ZR
  mul   r18, r22               // y -= floor((y - x + round_dn) · alpha / 256)
  mov   r23, r1
  mul   r19, r22
  add   r23, r0
  adc   r1, ZR
  sub   r16, r23
  sbc   r17, r1
.Lfilter_done:
  // |I| = (y · 10000 + 2^15) >> 16 (mA; 10000 = 0x2710), bytes 1..3 of the product
  ldi   r22, 0x27
  mul   r17, r22
  movw  r18, r0
  mul   r16, r22
  mov   r23, r0
  add   r18, r1
  adc   r19, ZR
  ldi   r22, 0x10
  mul   r17, r22
  add   r23, r0
  adc   r18, r1
  adc   r19, ZR
  mul   r16, r22
  add   r23, r1
  adc   r18, ZR
  adc   r19, ZR
  clr   r1
  lsl   r23
  adc   r18, r1
  adc   r19, r1

  // ---- the usual tick: store the measurements ----
  std   Z+SYNHAND_F_Y, r16
  std   Z+SYNHAND_F_Y+1, r17
  subi  r30, lo8(SYNHAND_J_FILTER)
  sbci  r31, hi8(SYNHAND_J_FILTER)
  std   Z+SYNHAND_J_POS, r24
  std   Z+SYNHAND_J_POS+1, r25
  std   Z+SYNHAND_J_I_ABS, r18
  std   Z+SYNHAND_J_I_ABS+1, r19
  clr   FLAGS
  // the foldback steps while |I| is above its level or the ceiling below the PWM limit
  cp    r20, r18
  cpc   r21, r19
  brge  1f
  rjmp  .Lfold
1:
  ldd   r22, Z+SYNHAND_J_STEADY
  sbrs  r22, 1
  rjmp  .Lfold
.Lfold_done:
  ldd   r22, Z+SYNHAND_J_MODE
  cpi   r22, SYNHAND_MODE_TORQUE
  breq  .Ltorque

  // position: inside the deadband the setpoint is the position itself
  ldd   r16, Z+SYNHAND_J_TARGET_POS
  ldd   r17, Z+SYNHAND_J_TARGET_POS+1
  movw  r22, r16
  sub   r22, r24
  sbc   r23, r25
  brvs  .Lsp_ovf
  sbrs  r23, 7
  rjmp  1f
  NEG16 r22, r23               // |target - pos|
1:
  ldd   r18, Z+SYNHAND_J_DEADBAND
  ldd   r19, Z+SYNHAND_J_DEADBAND+1
  cp    r18, r22
  cpc   r19, r23
  brlo  .Lsp_target            // unsigned: |e| may be 32768
.Lsp_pos:
  movw  r16, r24
.Lsp_target:
  subi  r30, lo8(-(SYNHAND_J_POS_PID))
  sbci  r31, hi8(-(SYNHAND_J_POS_PID))
  rjmp  .Lpid

.Lsp_ovf:                      // |target - pos| beyond 16 bits: 32767 at most is within a deadband
  sbrs  r23, 7                 // of 32767, and only if positive (the computed sign negative)
  rjmp  .Lsp_target
  ldd   r18, Z+SYNHAND_J_DEADBAND
  ldd   r19, Z+SYNHAND_J_DEADBAND+1
  cpi   r18, 0xFF
  ldi   r22, 0x7F
  cpc   r19, r22
  brne  .Lsp_target
  rjmp  .Lsp_pos

  // torque: the current target of the shaped torque, under the regulated level
.Ltorque:
  ldd   r16, Z+SYNHAND_J_SHAPED_TAU
  ldd   r17, Z+SYNHAND_J_SHAPED_TAU+1
  ldd   r22, Z+SYNHAND_J_TARGET_TAU
  ldd   r23, Z+SYNHAND_J_TARGET_TAU+1
  cp    r16, r22
  cpc   r17, r23
  breq  1f
  ldi   r22, SYNHAND_FLAG_TORQUE_SHAPED
  or    FLAGS, r22
1:
  set                          // torque mode: in bit 6 of the flags until the output (T is the
  bld   FLAGS, 6               // PID's own)
  ldd   r16, Z+SYNHAND_J_TAU_CURRENT
  ldd   r17, Z+SYNHAND_J_TAU_CURRENT+1
  cp    r20, r16
  cpc   r21, r17
  brge  2f
  movw  r16, r20
  ldi   r22, SYNHAND_FLAG_CURRENT_LIMITED
  or    FLAGS, r22
2:
  movw  r26, r16
  ldd   r22, Z+SYNHAND_J_DIR
  sbrs  r22, 7
  rjmp  3f
  NEG16 r26, r27
3:
  std   Z+SYNHAND_J_I_TARGET, r26
  std   Z+SYNHAND_J_I_TARGET+1, r27
  movw  r24, r18               // the measurement: |I|
  subi  r30, lo8(-(SYNHAND_J_CUR_PID))
  sbci  r31, hi8(-(SYNHAND_J_CUR_PID))

  // ---- the PID (Z): setpoint r16:r17, measurement r24:r25 ----
.Lpid:
  sub   r16, r24               // e = sub_sat16(sp, meas)
  sbc   r17, r25
  brvc  1f
  rjmp  .Le_sat
1:
.Le_have:
  movw  r22, r16
  sbrs  r23, 7
  rjmp  1f
  NEG16 r22, r23               // |e|, 32768 too
1:
  ldd   r18, Z+SYNHAND_P_E_LIM_PI
  ldd   r19, Z+SYNHAND_P_E_LIM_PI+1
  cp    r18, r22
  cpc   r19, r23
  brsh  1f
  rjmp  .Le_beyond
1:
  clt                          // T: the integral takes another clamp of e
.Le_p:
  // D on the measurement, low-passed: d_q4_ += (dm·16 - d_q4_) · 2^-d_shift
  ldd   r0, Z+SYNHAND_P_HAS_D
  tst   r0
  brne  1f
  rjmp  .Lno_d
1:
  ldd   r0, Z+SYNHAND_P_HAS_PREV
  tst   r0
  breq  .Ldm_first
  movw  r22, r24
  ldd   r0, Z+SYNHAND_P_PREV
  sub   r22, r0
  ldd   r0, Z+SYNHAND_P_PREV+1
  sbc   r23, r0
  brvc  1f
  rjmp  .Ldm_sat
1:
  mov   r18, r23               // within ±2047: the high byte + 8 within 0..15, and not -2048
  subi  r18, 0xF8
  cpi   r18, 16
  brsh  .Ldm_out
  cpse  r18, ZR
  rjmp  .Ldm_done
  tst   r22
  brne  .Ldm_done
  rjmp  .Ldm_lo
.Ldm_out:
  sbrc  r23, 7
  rjmp  .Ldm_lo
  rjmp  .Ldm_hi
.Ldm_first:                    // no measurement before: no change, and one from now on
  clr   r22
  clr   r23
  ldi   r18, 1
  std   Z+SYNHAND_P_HAS_PREV, r18
.Ldm_done:
  std   Z+SYNHAND_P_PREV, r24
  std   Z+SYNHAND_P_PREV+1, r25
  swap  r23                    // x = dm · 16: nibbles moved, |dm| <= 2047 keeps it in 16 bits
  andi  r23, 0xF0
  swap  r22
  eor   r23, r22
  andi  r22, 0xF0
  eor   r23, r22
  ldd   r18, Z+SYNHAND_P_D_Q4
  ldd   r19, Z+SYNHAND_P_D_Q4+1
  ldd   r20, Z+SYNHAND_P_D_ALPHA
  tst   r20
  brne  1f
  rjmp  .Ld_unfiltered
1:
  sub   r22, r18
  sbc   r23, r19
  brvc  1f
  rjmp  .Ld_wide
1:
  mul   r22, r20               // d_q4_ += floor(diff · alpha / 256), diff signed
  mov   r21, r1
  mulsu r23, r20
  add   r21, r0
  adc   r1, ZR
  add   r18, r21
  adc   r19, r1
  clr   r1
.Ld_have:
  std   Z+SYNHAND_P_D_Q4, r18
  std   Z+SYNHAND_P_D_Q4+1, r19
  ldd   r0, Z+SYNHAND_P_D_CLAMP
  tst   r0
  breq  1f
  rjmp  .Ld_clamp
1:
.Ld_clamped:
  ldd   r20, Z+SYNHAND_P_KD
  ldd   r21, Z+SYNHAND_P_KD+1
  MUL_GAIN SYNHAND_P_KD, r18, r19, r20, r21, r22, r23, r24, r25
.Lp:
  // P, then pd = P - D (D in r22..r25)
  ldd   r18, Z+SYNHAND_P_KP
  ldd   r19, Z+SYNHAND_P_KP+1
  MUL_GAIN SYNHAND_P_KP, r16, r17, r18, r19, r20, r21, r26, r27
  sub   r20, r22
  sbc   r21, r23
  sbc   r26, r24
  sbc   r27, r25
  std   Z+SYNHAND_P_PD, r20
  std   Z+SYNHAND_P_PD+1, r21
  std   Z+SYNHAND_P_PD+2, r26
  std   Z+SYNHAND_P_PD+3, r27

  // I: Q24 increment, its low byte into the carried fraction
  brtc  1f
  pop   r17                    // the error before its P clamp
  pop   r16
  ldd   r18, Z+SYNHAND_P_E_LIM_I
  ldd   r19, Z+SYNHAND_P_E_LIM_I+1
  rcall .Lclamp_sym
1:
  ldd   r18, Z+SYNHAND_P_KI
  ldd   r19, Z+SYNHAND_P_KI+1
  MUL_GAIN SYNHAND_P_KI, r16, r17, r18, r19, r22, r23, r24, r25
  ldd   r0, Z+SYNHAND_P_FRAC
  add   r0, r22
  std   Z+SYNHAND_P_FRAC, r0
  ldd   r16, Z+SYNHAND_P_INTEG
  ldd   r17, Z+SYNHAND_P_INTEG+1
  ldd   r18, Z+SYNHAND_P_INTEG+2
  ldd   r19, Z+SYNHAND_P_INTEG+3
  adc   r16, r23               // + (inc >> 8) + the fraction's carry
  adc   r17, r24
  adc   r18, r25
  adc   r19, ZR
  sbrc  r25, 7                 // inc >> 8's sign byte
  subi  r19, 1
  std   Z+SYNHAND_P_INTEG, r16
  std   Z+SYNHAND_P_INTEG+1, r17
  std   Z+SYNHAND_P_INTEG+2, r18
  std   Z+SYNHAND_P_INTEG+3, r19
  // the integrator and the sum inside [out_min, out_max): no clamp, the output is the sum rounded
  ldd   r22, Z+SYNHAND_P_OUT_MIN
  ldd   r23, Z+SYNHAND_P_OUT_MIN+1
  ldd   r24, Z+SYNHAND_P_OUT_MAX
  ldd   r25, Z+SYNHAND_P_OUT_MAX+1
  cp    r18, r22
  cpc   r19, r23
  brlt  .Lsaturate
  cp    r18, r24
  cpc   r19, r25
  brge  .Lsaturate
  add   r16, r20
  adc   r17, r21
  adc   r18, r26
  adc   r19, r27
  cp    r18, r22
  cpc   r19, r23
  brlt  .Lsat_lo
  cp    r18, r24
  cpc   r19, r25
  brge  .Lsat_hi
  lsl   r17
  adc   r18, r1
  adc   r19, r1
  rjmp  .Lout

.Lsaturate:                    // Pid::saturate(pd): the clamps at a limit; returns the sum
  movw  r24, r30
  movw  r22, r26               // pd in r20..r23
  push  r30
  push  r31
  call  PID_SATURATE
  pop   r31
  pop   r30
  lsl   r23                    // rounded: + 0x8000, >> 16
  adc   r24, r1
  adc   r25, r1
  movw  r18, r24
  rjmp  .Lout
  // The sum at a limit with the integrator inside them: Pid::saturate()'s second clamp alone.
  // The output is the limit; an integrator on that side keeps what brings the sum to it (not
  // below 0), its fraction cleared. Sum r16..r19, pd r20 r21 r26 r27, out_min r22:r23, out_max
  // r24:r25.
.Lsat_hi:
  cp    r18, r24               // exactly out_max · 2^16: not beyond, nothing changes
  cpc   r19, r25
  brne  1f
  or    r16, r17
  breq  .Lsat_hi_out
1:
  ldd   r16, Z+SYNHAND_P_INTEG
  ldd   r17, Z+SYNHAND_P_INTEG+1
  ldd   r18, Z+SYNHAND_P_INTEG+2
  ldd   r19, Z+SYNHAND_P_INTEG+3
  tst   r19
  brmi  .Lsat_hi_out
  or    r16, r17
  or    r16, r18
  or    r16, r19
  breq  .Lsat_hi_out           // the integrator at 0 stays
  clr   r16
  clr   r17
  movw  r18, r24
  sub   r16, r20               // out_max · 2^16 - pd, not below 0
  sbc   r17, r21
  sbc   r18, r26
  sbc   r19, r27
  brpl  .Lsat_store
  clr   r16
  clr   r17
  movw  r18, r16
  rjmp  .Lsat_store
.Lsat_hi_out:
  movw  r18, r24
  rjmp  .Lout
.Lsat_lo:
  ldd   r16, Z+SYNHAND_P_INTEG
  ldd   r17, Z+SYNHAND_P_INTEG+1
  ldd   r18, Z+SYNHAND_P_INTEG+2
  ldd   r19, Z+SYNHAND_P_INTEG+3
  tst   r19
  brpl  .Lsat_lo_out           // only a negative integrator moves
  clr   r16
  clr   r17
  movw  r18, r22
  sub   r16, r20               // out_min · 2^16 - pd, not above 0
  sbc   r17, r21
  sbc   r18, r26
  sbc   r19, r27
  brmi  1f
  clr   r16
  clr   r17
  movw  r18, r16
1:
  movw  r24, r22               // the output: out_min
.Lsat_store:
  std   Z+SYNHAND_P_INTEG, r16
  std   Z+SYNHAND_P_INTEG+1, r17
  std   Z+SYNHAND_P_INTEG+2, r18
  std   Z+SYNHAND_P_INTEG+3, r19
  std   Z+SYNHAND_P_FRAC, ZR
  movw  r18, r24
  rjmp  .Lout
.Lsat_lo_out:
  movw  r18, r22
  rjmp  .Lout
.Lout:
  std   Z+SYNHAND_P_OUT, r18
  std   Z+SYNHAND_P_OUT+1, r19

  // ---- the joint's output (Z back to the joint) ----
  sbrc  FLAGS, 6
  rjmp  .Lout_torque
  subi  r30, lo8(SYNHAND_J_POS_PID)
  sbci  r31, hi8(SYNHAND_J_POS_PID)
.Lout_joint:
  sbrc  FLAGS, 7               // the foldback stepped: its ceiling on the stack
  rjmp  .Lfold_out
.Lfold_back:
  ldd   r20, Z+SYNHAND_J_PWM_LIMIT
  ldd   r21, Z+SYNHAND_J_PWM_LIMIT+1
  cp    r18, r20
  cpc   r19, r21
  brge  2f
  movw  r22, r18
  add   r22, r20               // out + pwm_limit <= 0 (|out| <= 4095: no overflow)
  adc   r23, r21
  brmi  2f
  or    r22, r23
  brne  3f
2:
  ldi   r22, SYNHAND_FLAG_PWM_SATURATED
  or    FLAGS, r22
3:
  std   Z+SYNHAND_J_FLAGS, FLAGS
  std   Z+SYNHAND_J_PWM, r18
  std   Z+SYNHAND_J_PWM+1, r19
  ldd   r22, Z+SYNHAND_J_REVERSED
  tst   r22
  breq  4f
  NEG16 r18, r19
4:
  movw  r24, r18
  pop   r17
  pop   r16
  pop   r13
  pop   r2
  ret

.Lout_torque:
  subi  r30, lo8(SYNHAND_J_CUR_PID)
  sbci  r31, hi8(SYNHAND_J_CUR_PID)
  clt
  bld   FLAGS, 6
  ldd   r22, Z+SYNHAND_J_DIR
  sbrs  r22, 7
  rjmp  .Lout_joint
  NEG16 r18, r19               // the magnitude in the drive's direction
  rjmp  .Lout_joint

  // ---- the PID's rare paths ----


.Lno_d:                        // Kd = 0: the measurement kept, D = 0
  std   Z+SYNHAND_P_PREV, r24
  std   Z+SYNHAND_P_PREV+1, r25
  ldi   r18, 1
  std   Z+SYNHAND_P_HAS_PREV, r18
  clr   r22
  clr   r23
  clr   r24
  clr   r25
  rjmp  .Lp

.Le_sat:                       // the limit on the side of the true difference
  sbrc  r17, 7
  rjmp  1f
  ldi   r16, 0x00
  ldi   r17, 0x80
  rjmp  .Le_have
1:
  ldi   r16, 0xFF
  ldi   r17, 0x7F
  rjmp  .Le_have

.Le_beyond:                    // P and I clamp e each to their own bound
  set
  push  r16
  push  r17
  ldd   r18, Z+SYNHAND_P_E_LIM_P
  ldd   r19, Z+SYNHAND_P_E_LIM_P+1
  rcall .Lclamp_sym
  rjmp  .Le_p

.Ldm_sat:
  sbrc  r23, 7                 // the computed sign negative: the change was positive
  rjmp  .Ldm_hi
.Ldm_lo:
  ldi   r22, lo8(-2047)
  ldi   r23, hi8(-2047)
  rjmp  .Ldm_done
.Ldm_hi:
  ldi   r22, lo8(2047)
  ldi   r23, hi8(2047)
  rjmp  .Ldm_done

.Ld_unfiltered:                // d_shift 0
  movw  r18, r22
  rjmp  .Ld_have

.Ld_wide:                      // diff beyond 16 bits: its 17th bit the opposite of the computed sign
  ldi   r20, 0xFF
  sbrc  r23, 7
  clr   r20
  ldd   r21, Z+SYNHAND_P_D_SHIFT
1:
  asr   r20
  ror   r23
  ror   r22
  dec   r21
  brne  1b
  add   r18, r22
  adc   r19, r23
  rjmp  .Ld_have

.Ld_clamp:                     // the D term's overflow bound
  ldd   r20, Z+SYNHAND_P_D_LIM
  ldd   r21, Z+SYNHAND_P_D_LIM+1
  cp    r20, r18
  cpc   r21, r19
  brge  1f
  movw  r18, r20
  rjmp  .Ld_clamped
1:
  clr   r22
  clr   r23
  sub   r22, r20
  sbc   r23, r21
  cp    r18, r22
  cpc   r19, r23
  brge  2f
  movw  r18, r22
2:
  rjmp  .Ld_clamped

  // ---- the foldback (Joint::update_general's): the PWM ceiling integrates (regulate - |I|) ----
  // In: regulate r20:r21, |I| r18:r19, the position r24:r25 (all kept), Z the joint.
.Lfold:
  movw  r22, r20
  sub   r22, r18               // over = regulate - |I|, both within 0..10000
  sbc   r23, r19
  brpl  2f
  ldd   r26, Z+SYNHAND_J_LIMIT_MA
  ldd   r27, Z+SYNHAND_J_LIMIT_MA+1
  cp    r26, r18
  cpc   r27, r19
  brge  1f
  ldi   r26, SYNHAND_FLAG_OVERCURRENT
  or    FLAGS, r26
1:
  // above the level the ceiling starts from the drive applied (the last tick's PWM)
  ldd   r26, Z+SYNHAND_J_PWM
  ldd   r27, Z+SYNHAND_J_PWM+1
  sbrs  r27, 7
  rjmp  1f
  NEG16 r26, r27
1:
  ldd   r16, Z+SYNHAND_J_CAP_Q16+2
  ldd   r17, Z+SYNHAND_J_CAP_Q16+3
  cp    r26, r16
  cpc   r27, r17
  brge  2f
  std   Z+SYNHAND_J_CAP_Q16, ZR
  std   Z+SYNHAND_J_CAP_Q16+1, ZR
  std   Z+SYNHAND_J_CAP_Q16+2, r26
  std   Z+SYNHAND_J_CAP_Q16+3, r27
2:
  // cap_q16_ += over · fold_q16_, within [0, pwm_limit · 2^16]
  ldd   r16, Z+SYNHAND_J_FOLD_Q16
  ldd   r17, Z+SYNHAND_J_FOLD_Q16+1
  mul   r22, r16
  movw  r26, r0
  mulsu r23, r17
  movw  r24, r0
  mul   r22, r17
  add   r27, r0
  adc   r24, r1
  adc   r25, ZR
  mulsu r23, r16
  sbc   r25, ZR
  add   r27, r0
  adc   r24, r1
  adc   r25, ZR
  clr   r1
  ldd   r0, Z+SYNHAND_J_CAP_Q16
  add   r26, r0
  ldd   r0, Z+SYNHAND_J_CAP_Q16+1
  adc   r27, r0
  ldd   r0, Z+SYNHAND_J_CAP_Q16+2
  adc   r24, r0
  ldd   r0, Z+SYNHAND_J_CAP_Q16+3
  adc   r25, r0                // |cap| < 2^26, |step| < 2^29: no overflow
  // steady_ bit 1 (Joint::refresh_steady) set again exactly when the ceiling is at the limit
  ldi   r22, 1                 // (ldi and ldd keep the flags)
  ldd   r16, Z+SYNHAND_J_PWM_LIMIT
  ldd   r17, Z+SYNHAND_J_PWM_LIMIT+1
  brmi  .Lcap_zero
  cp    r24, r16
  cpc   r25, r17
  brlt  .Lcap_ok               // below the limit's integer part
.Lcap_max:                     // at or beyond it: the limit
  movw  r24, r16
  clr   r26
  clr   r27
  ldi   r22, 3
  rjmp  .Lcap_ok
.Lcap_zero:
  clr   r24
  clr   r25
  clr   r26
  clr   r27
  or    r16, r17               // 0 is the limit too when the PWM limit is 0
  brne  .Lcap_ok
  ldi   r22, 3
.Lcap_ok:
  std   Z+SYNHAND_J_CAP_Q16, r26
  std   Z+SYNHAND_J_CAP_Q16+1, r27
  std   Z+SYNHAND_J_CAP_Q16+2, r24
  std   Z+SYNHAND_J_CAP_Q16+3, r25
  std   Z+SYNHAND_J_STEADY, r22
  ldd   r24, Z+SYNHAND_J_POS   // the position again (stored above)
  ldd   r25, Z+SYNHAND_J_POS+1
  ldi   r22, 0x80              // the output clamps to the ceiling (read back there)
  or    FLAGS, r22
  rjmp  .Lfold_done

  // the output within ±ceiling; the loop told what was applied if that changed it
.Lfold_out:
  mov   r22, FLAGS
  andi  r22, 0x7F
  mov   FLAGS, r22
  ldd   r16, Z+SYNHAND_J_CAP_Q16+2
  ldd   r17, Z+SYNHAND_J_CAP_Q16+3
  cp    r16, r18
  cpc   r17, r19
  brge  1f
  movw  r18, r16               // above +ceiling
  rjmp  2f
1:
  clr   r22
  clr   r23
  sub   r22, r16
  sbc   r23, r17
  cp    r18, r22
  cpc   r19, r23
  brlt  7f
  rjmp  .Lfold_back
7:
  movw  r18, r22               // below -ceiling
2:
  ldi   r22, SYNHAND_FLAG_CURRENT_LIMITED
  or    FLAGS, r22
  movw  r16, r18               // kept across the track
  movw  r22, r18
  ldd   r20, Z+SYNHAND_J_MODE
  cpi   r20, SYNHAND_MODE_TORQUE
  breq  3f
  subi  r30, lo8(-(SYNHAND_J_POS_PID))
  sbci  r31, hi8(-(SYNHAND_J_POS_PID))
  rcall .Ltrack
  subi  r30, lo8(SYNHAND_J_POS_PID)
  sbci  r31, hi8(SYNHAND_J_POS_PID)
  rjmp  5f
3:
  ldd   r20, Z+SYNHAND_J_DIR   // the magnitude loop: along the drive, at least 0
  sbrs  r20, 7
  rjmp  4f
  NEG16 r22, r23
4:
  sbrs  r23, 7
  rjmp  6f
  clr   r22
  clr   r23
6:
  subi  r30, lo8(-(SYNHAND_J_CUR_PID))
  sbci  r31, hi8(-(SYNHAND_J_CUR_PID))
  rcall .Ltrack
  subi  r30, lo8(SYNHAND_J_CUR_PID)
  sbci  r31, hi8(SYNHAND_J_CUR_PID)
5:
  movw  r18, r16
  rjmp  .Lfold_back

// Pid::track(applied) for the PID at Z, applied in r22:r23: the output a = applied within
// [out_min, out_max], the integrator a·2^16 - pd within [min(out_min, 0), max(out_max, 0)]·2^16,
// its fraction 0. Uses r0, r18..r27.
.Ltrack:
  ldd   r18, Z+SYNHAND_P_OUT_MIN
  ldd   r19, Z+SYNHAND_P_OUT_MIN+1
  ldd   r20, Z+SYNHAND_P_OUT_MAX
  ldd   r21, Z+SYNHAND_P_OUT_MAX+1
  cp    r22, r18
  cpc   r23, r19
  brge  1f
  movw  r22, r18
1:
  cp    r20, r22
  cpc   r21, r23
  brge  2f
  movw  r22, r20
2:
  std   Z+SYNHAND_P_OUT, r22
  std   Z+SYNHAND_P_OUT+1, r23
  clr   r24                    // a·2^16 - pd (|a| < 2^12, |pd| < 2^30: no overflow)
  clr   r25
  movw  r26, r22
  SUB32_Z SYNHAND_P_PD, r24, r25, r26, r27
  sbrs  r19, 7                 // min(out_min, 0)
  clr   r18
  sbrs  r19, 7
  clr   r19
  cp    r24, ZR
  cpc   r25, ZR
  cpc   r26, r18
  cpc   r27, r19
  brge  3f
  clr   r24                    // below: the lower bound
  clr   r25
  movw  r26, r18
  rjmp  5f
3:
  sbrc  r21, 7                 // max(out_max, 0)
  clr   r20
  sbrc  r21, 7
  clr   r21
  cp    ZR, r24
  cpc   ZR, r25
  cpc   r20, r26
  cpc   r21, r27
  brge  5f
  clr   r24                    // above: the upper bound
  clr   r25
  movw  r26, r20
5:
  std   Z+SYNHAND_P_INTEG, r24
  std   Z+SYNHAND_P_INTEG+1, r25
  std   Z+SYNHAND_P_INTEG+2, r26
  std   Z+SYNHAND_P_INTEG+3, r27
  std   Z+SYNHAND_P_FRAC, ZR
  ret

// r16:r17 = clamp(r16:r17, -lim, lim), lim = r18:r19 >= 0; uses r22:r23.
.Lclamp_sym:
  cp    r18, r16
  cpc   r19, r17
  brge  1f
  movw  r16, r18
  ret
1:
  clr   r22
  clr   r23
  sub   r22, r18
  sbc   r23, r19
  cp    r16, r22
  cpc   r17, r23
  brge  2f
  movw  r16, r22
2:
  ret

  .size UPDATE, . - UPDATE
