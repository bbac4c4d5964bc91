"""Pure core: numpy only, never imports rclpy."""
