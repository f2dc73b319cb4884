#pragma once
// TEST-ONLY stand-in of the OpenHaptics HD API, written by this project from the public function
// names and the SDK's documented constant values (hdDefines.h of OpenHaptics 3.0; the values are
// listed in docs/reference.md#openhaptics-hd-api). Nothing else is taken from the vendor: the
// declarations are our own, with the SDK's names, types and values, so the backend compiles
// against either and a constant the backend got wrong fails here as it would on a real device.
// The scripting side is in hd_standin_control.hpp.

#ifdef __cplusplus
extern "C" {
#endif

typedef unsigned int HHD;
typedef unsigned int HDenum;
typedef unsigned int HDerror;
typedef unsigned int HDCallbackCode;
typedef unsigned long HDSchedulerHandle;
typedef unsigned long HDulong;
typedef unsigned short HDushort;
typedef unsigned char HDboolean;
typedef int HDint;
typedef double HDdouble;
typedef const char* HDstring;

#define HDCALLBACK
typedef HDCallbackCode(HDCALLBACK* HDSchedulerCallback)(void* user_data);

/// Error record returned by hdGetError() (most recent first; HD_SUCCESS when the stack is empty).
typedef struct {
  HDerror errorCode;
  int internalErrorCode;
  HHD hHD;
} HDErrorInfo;

#ifdef __cplusplus
#define HD_DEFAULT_DEVICE nullptr
#else
#define HD_DEFAULT_DEVICE ((HDstring)0)
#endif
#define HD_INVALID_HANDLE 0xFFFFFFFFu

/* Error codes: function, force, device, frame, scheduler, licence. */
#define HD_SUCCESS 0x0000u
#define HD_INVALID_ENUM 0x0100u
#define HD_INVALID_VALUE 0x0101u
#define HD_INVALID_OPERATION 0x0102u
#define HD_INVALID_INPUT_TYPE 0x0103u
#define HD_BAD_HANDLE 0x0104u
#define HD_WARM_MOTORS 0x0200u
#define HD_EXCEEDED_MAX_FORCE 0x0201u
#define HD_EXCEEDED_MAX_FORCE_IMPULSE 0x0202u
#define HD_EXCEEDED_MAX_VELOCITY 0x0203u
#define HD_FORCE_ERROR 0x0204u
#define HD_DEVICE_FAULT 0x0300u
#define HD_DEVICE_ALREADY_INITIATED 0x0301u
#define HD_COMM_ERROR 0x0302u
#define HD_COMM_CONFIG_ERROR 0x0303u
#define HD_TIMER_ERROR 0x0304u
#define HD_ILLEGAL_BEGIN 0x0400u
#define HD_ILLEGAL_END 0x0401u
#define HD_FRAME_ERROR 0x0402u
#define HD_INVALID_PRIORITY 0x0500u
#define HD_SCHEDULER_FULL 0x0501u
#define HD_INVALID_LICENSE 0x0600u
#define HD_DEVICE_ERROR(info) ((info).errorCode != HD_SUCCESS)

#define HD_CALLBACK_DONE 0u
#define HD_CALLBACK_CONTINUE 1u
#define HD_MAX_SCHEDULER_PRIORITY 0xFFFFu
#define HD_MIN_SCHEDULER_PRIORITY 0x0000u
#define HD_DEFAULT_SCHEDULER_PRIORITY 0x7FFFu

/* Capabilities (hdEnable / hdDisable). */
#define HD_FORCE_OUTPUT 0x4000u
#define HD_MAX_FORCE_CLAMPING 0x4001u
#define HD_FORCE_RAMPING 0x4002u

/* Parameters (hdGet* / hdSet*). */
#define HD_CURRENT_BUTTONS 0x2000u
#define HD_CURRENT_SAFETY_SWITCH 0x2001u
#define HD_CURRENT_INKWELL_SWITCH 0x2002u
#define HD_CURRENT_POSITION 0x2050u
#define HD_CURRENT_VELOCITY 0x2051u
#define HD_CURRENT_TRANSFORM 0x2052u
#define HD_CURRENT_JOINT_ANGLES 0x2100u
#define HD_CURRENT_GIMBAL_ANGLES 0x2150u
#define HD_DEVICE_MODEL_TYPE 0x2501u
#define HD_DEVICE_DRIVER_VERSION 0x2502u
#define HD_DEVICE_VENDOR 0x2503u
#define HD_DEVICE_SERIAL_NUMBER 0x2504u
#define HD_USABLE_WORKSPACE_DIMENSIONS 0x2551u
#define HD_CALIBRATION_STYLE 0x2555u
#define HD_UPDATE_RATE 0x2600u
#define HD_NOMINAL_MAX_FORCE 0x2603u
#define HD_NOMINAL_MAX_CONTINUOUS_FORCE 0x2604u
#define HD_CURRENT_FORCE 0x2700u

/* Calibration: hdCheckCalibration() results and styles (HD_CALIBRATION_STYLE bit mask). */
#define HD_CALIBRATION_OK 0x5000u
#define HD_CALIBRATION_NEEDS_UPDATE 0x5001u
#define HD_CALIBRATION_NEEDS_MANUAL_INPUT 0x5002u
#define HD_CALIBRATION_ENCODER_RESET (1u << 0)
#define HD_CALIBRATION_AUTO (1u << 1)
#define HD_CALIBRATION_INKWELL (1u << 2)

/* Button masks (HD_CURRENT_BUTTONS). */
#define HD_DEVICE_BUTTON_1 (1u << 0)
#define HD_DEVICE_BUTTON_2 (1u << 1)
#define HD_DEVICE_BUTTON_3 (1u << 2)
#define HD_DEVICE_BUTTON_4 (1u << 3)

HHD hdInitDevice(HDstring config_name);
void hdDisableDevice(HHD hhd);
void hdEnable(HDenum cap);
void hdDisable(HDenum cap);
void hdStartScheduler(void);
void hdStopScheduler(void);
void hdSetSchedulerRate(HDulong rate_hz);
HDSchedulerHandle hdScheduleAsynchronous(HDSchedulerCallback callback, void* user_data,
                                         HDushort priority);
void hdUnschedule(HDSchedulerHandle handle);
void hdBeginFrame(HHD hhd);
void hdEndFrame(HHD hhd);
void hdGetDoublev(HDenum name, HDdouble* value);
void hdGetIntegerv(HDenum name, HDint* value);
void hdSetDoublev(HDenum name, const HDdouble* value);
HDstring hdGetString(HDenum name);
HDErrorInfo hdGetError(void);
HDstring hdGetErrorString(HDerror code);
HDenum hdCheckCalibration(void);
void hdUpdateCalibration(HDenum style);

#ifdef __cplusplus
}
#endif
