"""pedsense.model"""
