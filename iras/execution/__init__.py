"""The assembly execution planner and the execution monitor (Sec. VIII, IX)."""
