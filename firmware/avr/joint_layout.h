// joint_layout.h — where joint_update.S finds the fields of a Joint, its two Pids, its current
// filter and a JointInput, and the values of the enums it tests. Plain #defines, so the assembler
// reads them too; joint_layout.cpp holds each one to the compiler's own offsetof and value, so a
// change of the classes that moves a field stops the build instead of the joint.
#pragma once

// JointInput (joint_update.S reads the encoder count and the ADC reading in a row)
#define SYNHAND_IN_ENCODER 0
#define SYNHAND_IN_ADC 4
#define SYNHAND_IN_DT 6
#define SYNHAND_IN_CAP 8

// Joint (every field within ldd's reach of 63 bytes, the Pids and the filter further on)
#define SYNHAND_J_CAP_Q16 0
#define SYNHAND_J_POS 4
#define SYNHAND_J_TARGET_POS 6
#define SYNHAND_J_TARGET_TAU 8
#define SYNHAND_J_SHAPED_TAU 10
#define SYNHAND_J_TAU_CURRENT 12
#define SYNHAND_J_I_TARGET 14
#define SYNHAND_J_I_ABS 16
#define SYNHAND_J_PWM 18
#define SYNHAND_J_DIR 22
#define SYNHAND_J_MODE 23
#define SYNHAND_J_FLAGS 24
#define SYNHAND_J_STEADY 28
#define SYNHAND_J_ZERO_COUNT 29
#define SYNHAND_J_POS_PER_COUNT 33
#define SYNHAND_J_COUNT_LIM 37
#define SYNHAND_J_ZERO_FRAC 39
#define SYNHAND_J_POS_MIN 41
#define SYNHAND_J_POS_MAX 43
#define SYNHAND_J_FOLD_Q16 45
#define SYNHAND_J_DEADBAND 49
#define SYNHAND_J_LIMIT_MA 51
#define SYNHAND_J_REGULATE_CAPPED 55
#define SYNHAND_J_PWM_LIMIT 57
#define SYNHAND_J_DT_NOM 59
#define SYNHAND_J_REVERSED 61
#define SYNHAND_J_POS_PID 66
#define SYNHAND_J_CUR_PID 109
#define SYNHAND_J_FILTER 166

// Pid
#define SYNHAND_P_KP 0  // Gain16: m (2 bytes), k (1)
#define SYNHAND_P_KI 3
#define SYNHAND_P_KD 6
#define SYNHAND_P_INTEG 9
#define SYNHAND_P_PD 13
#define SYNHAND_P_PREV 17
#define SYNHAND_P_D_Q4 19
#define SYNHAND_P_D_LIM 21
#define SYNHAND_P_E_LIM_P 23
#define SYNHAND_P_E_LIM_I 25
#define SYNHAND_P_E_LIM_PI 27
#define SYNHAND_P_OUT_MIN 29
#define SYNHAND_P_OUT_MAX 31
#define SYNHAND_P_OUT 33
#define SYNHAND_P_FRAC 37
#define SYNHAND_P_D_SHIFT 38
#define SYNHAND_P_D_ALPHA 39
#define SYNHAND_P_HAS_D 40
#define SYNHAND_P_D_CLAMP 41
#define SYNHAND_P_HAS_PREV 42

// CurrentFilter
#define SYNHAND_F_Y 0
#define SYNHAND_F_ROUND_UP 6
#define SYNHAND_F_ROUND_DN 7
#define SYNHAND_F_ALPHA 11

// enum values
#define SYNHAND_MODE_TORQUE 2
#define SYNHAND_FLAG_CURRENT_LIMITED 0x02
#define SYNHAND_FLAG_OVERCURRENT 0x04
#define SYNHAND_FLAG_TORQUE_SHAPED 0x08
#define SYNHAND_FLAG_PWM_SATURATED 0x10
